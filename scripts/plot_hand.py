#!/usr/bin/python3
"""Plots of `predyn hand torques|forces|grasp` results.

    /usr/bin/python3 scripts/plot_hand.py RESULT_DIR [--title TEXT]

Reads RESULT_DIR/torques.csv (or grasp_torques.csv), RESULT_DIR/posture.csv and, when present,
RESULT_DIR/grasp.json; writes RESULT_DIR/torques.png (joint torques per finger as bars, the paper's
Fig. 22 / 24 layout, with tau/tau_max above each bar) and RESULT_DIR/posture.png (the hand in two
views, top x-y and side x-z, bones as lines, contact points, the applied forces as arrows and the
grasped object's outline). Uses only the standard library and matplotlib (Debian's python3-matplotlib).
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FINGER_COLOURS = {"wrist": "#7f7f7f", "thumb": "#d62728", "index": "#1f77b4", "middle": "#2ca02c",
                  "ring": "#9467bd", "little": "#ff7f0e"}


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def short(joint, finger):
    name = joint[len(finger) + 1:] if joint.startswith(finger + "_") else joint
    return name.replace("_flexion", "").replace("_abduction", " abd").replace("_deviation", " dev").upper()


def plot_torques(rows, out, title):
    fingers = []
    for r in rows:
        if r["finger"] not in fingers:
            fingers.append(r["finger"])
    fig, axes = plt.subplots(1, len(fingers), figsize=(2.6 * len(fingers), 3.8), sharey=True)
    for ax, finger in zip(axes, fingers):
        sel = [r for r in rows if r["finger"] == finger]
        labels = [short(r["joint"], finger) for r in sel]
        tau = [1000.0 * float(r["torque"]) for r in sel]  # N mm, as the paper's figures
        bars = ax.bar(range(len(sel)), tau, color=FINGER_COLOURS.get(finger, "#333333"))
        for b, r in zip(bars, sel):
            ratio = float(r["ratio"])
            ax.annotate(f"{ratio:.2f}", (b.get_x() + b.get_width() / 2, b.get_height()), ha="center",
                        va="bottom" if b.get_height() >= 0 else "top", fontsize=7)
        ax.set_xticks(range(len(sel)))
        ax.set_xticklabels(labels, rotation=60, ha="right", fontsize=8)
        ax.set_title(finger)
        ax.axhline(0, color="black", linewidth=0.6)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("joint torque (N mm); label: tau / tau_max")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def object_outline(o):
    """Edges (pairs of 3-D points) of the grasped object: a sphere's three great circles, a cylinder's end
    circles and four generators (any axis), a box's twelve edges (its own axes)."""
    import math
    c = o["position"]
    add = lambda p, q, s=1.0: [p[i] + s * q[i] for i in range(3)]
    cross = lambda p, q: [p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]]
    def norm(p):
        n = math.sqrt(sum(x * x for x in p))
        return [x / n for x in p]
    def circle(centre, e1, e2, r, n=48):
        pts = [add(add(centre, e1, r * math.cos(2 * math.pi * k / n)), e2, r * math.sin(2 * math.pi * k / n))
               for k in range(n + 1)]
        return list(zip(pts[:-1], pts[1:]))
    if o["shape"] == "box":
        ex, ey = norm(o["x_axis"]), norm(o["y_axis"])
        axes = [ex, ey, cross(ex, ey)]
        h = [s / 2 for s in o["size"]]
        corner = lambda sx, sy, sz: add(add(add(c, axes[0], sx * h[0]), axes[1], sy * h[1]), axes[2], sz * h[2])
        edges = []
        for sx in (-1, 1):
            for sy in (-1, 1):
                for sz in (-1, 1):
                    if sx < 0: edges.append((corner(sx, sy, sz), corner(1, sy, sz)))
                    if sy < 0: edges.append((corner(sx, sy, sz), corner(sx, 1, sz)))
                    if sz < 0: edges.append((corner(sx, sy, sz), corner(sx, sy, 1)))
        return edges
    r = o["radius"]
    if o["shape"] == "sphere":
        return circle(c, [1, 0, 0], [0, 1, 0], r) + circle(c, [1, 0, 0], [0, 0, 1], r) + circle(c, [0, 1, 0], [0, 0, 1], r)
    a = norm(o.get("axis", [0, 1, 0]))
    e1 = norm(cross(a, [0, 0, 1]) if abs(a[2]) < 0.9 else cross(a, [1, 0, 0]))
    e2 = cross(a, e1)
    ends = [add(c, a, -o["length"] / 2), add(c, a, o["length"] / 2)]
    edges = circle(ends[0], e1, e2, r) + circle(ends[1], e1, e2, r)
    for k in range(4):
        t = math.pi / 2 * k
        off = [r * (math.cos(t) * e1[i] + math.sin(t) * e2[i]) for i in range(3)]
        edges.append((add(ends[0], off), add(ends[1], off)))
    return edges


def plot_posture(rows, grasp, out, title):
    joints = {r["name"]: r for r in rows if r["kind"] == "joint"}
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    views = [("x", "y", "top view (x distal, y radial)"), ("x", "z", "side view (x distal, z dorsal)")]
    forces = [r for r in rows if r["kind"] == "load"]
    fmax = max([math.sqrt(sum(float(r[k]) ** 2 for k in ("vx", "vy", "vz"))) for r in forces] + [1e-9])
    for ax, (a, b, label) in zip(axes, views):
        for r in joints.values():
            parent = joints.get(r["parent"])
            pa = (float(parent[a]), float(parent[b])) if parent else (0.0, 0.0)
            ax.plot([pa[0], float(r[a])], [pa[1], float(r[b])], "-o", color=FINGER_COLOURS.get(r["finger"], "k"),
                    markersize=3, linewidth=2)
        for r in rows:
            if r["kind"] == "contact":
                ax.plot(float(r[a]), float(r[b]), "s", color=FINGER_COLOURS.get(r["finger"], "k"), markersize=3,
                        alpha=0.6)
        scale = 0.02 / fmax  # the largest force is drawn 2 cm long
        for r in forces:
            ax.annotate("", xy=(float(r[a]) + scale * float(r["v" + a]), float(r[b]) + scale * float(r["v" + b])),
                        xytext=(float(r[a]), float(r[b])), arrowprops=dict(arrowstyle="->", color="black", lw=1))
        if grasp:
            o = grasp["object"]
            c = o["position"]
            ia, ib = "xyz".index(a), "xyz".index(b)
            for u, v in object_outline(o):  # projected edges of the object
                ax.plot([u[ia], v[ia]], [u[ib], v[ib]], color="black", linestyle="--", lw=0.8)
        ax.set_aspect("equal")
        ax.set_xlabel(a + " (m)")
        ax.set_ylabel(b + " (m)")
        ax.set_title(label)
        ax.grid(alpha=0.3)
    fig.suptitle(title + (f"  (forces: largest {fmax:.2f} N = 2 cm)" if forces else ""))
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("result_dir")
    ap.add_argument("--title", default="")
    args = ap.parse_args()
    d = args.result_dir
    torques = os.path.join(d, "torques.csv")
    if not os.path.exists(torques):
        torques = os.path.join(d, "grasp_torques.csv")
    posture = os.path.join(d, "posture.csv")
    if not os.path.exists(posture):
        sys.exit(f"plot_hand.py: {posture} not found (run predyn hand torques|forces|grasp --out {d})")
    grasp = None
    if os.path.exists(os.path.join(d, "grasp.json")):
        with open(os.path.join(d, "grasp.json")) as f:
            grasp = json.load(f)
    title = args.title or os.path.basename(os.path.normpath(d))
    written = []
    if os.path.exists(torques):
        plot_torques(read_csv(torques), os.path.join(d, "torques.png"), title)
        written.append(os.path.join(d, "torques.png"))
    plot_posture(read_csv(posture), grasp, os.path.join(d, "posture.png"), title)
    written.append(os.path.join(d, "posture.png"))
    print("wrote " + ", ".join(written))


if __name__ == "__main__":
    main()
