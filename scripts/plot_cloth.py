#!/usr/bin/python3
"""Plots of `predyn cloth` runs (the paper's Figs. 10-13, arm-sleeve study).

usage: /usr/bin/python3 scripts/plot_cloth.py OUT_DIR RUN_DIR [RUN_DIR ...]

Writes OUT_DIR/torque_vs_angle.png (resisting torque about the elbow against flexion, one curve per
run; dashed in the same colour, where a run has any, the torque without the part from fabric pinched
between the two overlapping ellipsoids, docs/cloth.md), OUT_DIR/slide_vs_angle.png (how far the sleeve's end ring moved along the forearm) and, for
each run, OUT_DIR/<run>_snapshots.png: side views (along the flexion axis) of the garment at the
frames closest to 37° and 57°, coloured by contact traction, with the ellipsoids' outlines.
"""
import csv
import json
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402


def read_steps(run):
    with open(os.path.join(run, "steps.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["phase"] == "motion"]
    return rows


def read_vtu(path):
    text = open(path).read()

    def array(name):
        m = re.search(r'Name="%s"[^>]*>\s*(.*?)</DataArray>' % re.escape(name), text, re.S)
        return [float(v) for v in m.group(1).split()] if m else []

    pts = array("Points")
    pts = [pts[i:i + 3] for i in range(0, len(pts), 3)]
    con = [int(v) for v in array("connectivity")]
    tris = [con[i:i + 3] for i in range(0, len(con), 3)]
    tr = array("contact_traction_Pa")
    tr = [sum(c * c for c in tr[i:i + 3]) ** 0.5 for i in range(0, len(tr), 3)]
    return pts, tris, tr


def frames(run):
    text = open(os.path.join(run, "garment.pvd")).read()
    return [(float(t), f) for t, f in re.findall(r'timestep="([^"]+)" file="([^"]+)"', text)]


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out, runs = sys.argv[1], sys.argv[2:]
    os.makedirs(out, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6, 4))
    fig2, ax2 = plt.subplots(figsize=(6, 4))
    for run in runs:
        name = json.load(open(os.path.join(run, "summary.json")))["name"]
        rows = read_steps(run)
        ang = [float(r["angle_deg"]) for r in rows]
        torque = [float(r["resisting_torque_Nm"]) for r in rows]
        line, = ax.plot(ang, torque, label=name)
        # the part from fabric pinched where the two ellipsoids overlap (the elbow crease), if any
        pinch = [float(r.get("pinch_torque_Nm") or 0.0) for r in rows]
        if any(p != 0.0 for p in pinch):
            ax.plot(ang, [a - b for a, b in zip(torque, pinch)], ls="--", color=line.get_color(),
                    label="%s, without fabric pinched between the bodies" % name)
        ax2.plot(ang, [float(r["slide_mm"]) for r in rows], label=name)
        # snapshots at 37 and 57 degrees
        def angle_at(t):
            return float(min(rows, key=lambda r: abs(float(r["time"]) - t))["angle_deg"]) if rows else 0.0

        fr = frames(run)
        picks = [(target, min(fr, key=lambda tf: abs(angle_at(tf[0]) - target))) for target in (37.0, 57.0)]
        fig3, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
        for a, (target, (t, f)) in zip(axes, picks):
            pts, tris, tr = read_vtu(os.path.join(run, f))
            polys = [[(pts[i][0], pts[i][1]) for i in tri] for tri in tris]
            col = [max(tr[i] for i in tri) for tri in tris]
            pc = PolyCollection(polys, array=col, cmap="viridis", edgecolors="0.3", linewidths=0.2)
            a.add_collection(pc)
            bpts, btris, _ = read_vtu(os.path.join(run, f.replace("garment_", "bodies_")))
            a.scatter([p[0] for p in bpts], [p[1] for p in bpts], s=0.5, c="0.6")
            a.set_aspect("equal")
            a.autoscale()
            a.set_title("%s: %.0f° (t = %.3f s)" % (name, angle_at(t), t))
            a.set_xlabel("x (m)")
            fig3.colorbar(pc, ax=a, label="contact traction (Pa)")
        axes[0].set_ylabel("y (m)")
        fig3.tight_layout()
        fig3.savefig(os.path.join(out, "%s_snapshots.png" % name), dpi=120)
        plt.close(fig3)
    def save_curves(figure, axis, ylabel, filename):
        axis.set_xlabel("elbow flexion (deg)")
        axis.set_ylabel(ylabel)
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize="small")
        figure.tight_layout()
        figure.savefig(os.path.join(out, filename), dpi=120)

    save_curves(fig, ax, "resisting torque (N·m)", "torque_vs_angle.png")
    save_curves(fig2, ax2, "sleeve end along the forearm (mm)", "slide_vs_angle.png")
    print("wrote", os.path.join(out, "torque_vs_angle.png"), "and", len(runs), "snapshot figures")


if __name__ == "__main__":
    main()
