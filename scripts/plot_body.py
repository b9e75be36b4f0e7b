#!/usr/bin/python3
"""Plots a body-model result of `predyn solve` (a folder with solution.csv and summary.json; see
docs/problem-format.md, "Outputs"): stick figures of the motion seen from the side, the largest net
joint torques, the ground reaction forces and the centre of mass height over time, phases marked.
Prints the headline figures: the centre of mass' rise above its start and its upward speed when
the contact forces first stop acting (a jump's take-off velocity).

    /usr/bin/python3 scripts/plot_body.py results/jump out.png [--title T] [--frames 8] [--joints J1,J2]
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


def read_result(folder):
    csv_path, json_path = os.path.join(folder, "solution.csv"), os.path.join(folder, "summary.json")
    for p in (csv_path, json_path):
        if not os.path.isfile(p):
            sys.exit(f"{p}: missing (expected a folder written by predyn solve)")
    with open(json_path) as f:
        summary = json.load(f)
    if "body" not in summary:
        sys.exit(f"{json_path}: no 'body' section: not the result of a problem with a body model")
    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = {name: [float(r[i]) for r in body] for i, name in enumerate(header)}
    return summary, cols


def phase_starts(summary):
    return [(p["start_time_s"], p["name"]) for p in summary["phases"]]


def mark_phases(ax, summary):
    for t, name in phase_starts(summary):
        ax.axvline(t, color="0.8", lw=0.8, zorder=0)
        ax.text(t, 1.0, " " + name, transform=ax.get_xaxis_transform(), fontsize=7, va="top", color="0.4")


def finite_rows(cols, name):
    return [i for i, v in enumerate(cols[name]) if math.isfinite(v)]


def stick_figures(ax, summary, cols, frames):
    tree = summary["body"]["tree"]
    t = cols["time"]
    rows = finite_rows(cols, "com_x")
    picks = [rows[round(k * (len(rows) - 1) / max(frames - 1, 1))] for k in range(frames)]
    span = max(cols[f"origin_{j['joint']}_z"][i] for i in rows for j in tree)
    shift = 0.7 * max(span, 0.5)
    forces = sorted({n[len("force_"):-2] for n in cols if n.startswith("force_") and n.endswith("_z")})
    for k, i in enumerate(picks):
        dx = k * shift - cols["com_x"][i]
        types = {j["joint"]: j["type"] for j in tree}
        for j in tree:
            # a prismatic parent (the floating base's translations) is no bone
            if j["parent"] is None or types[j["parent"]] == "prismatic":
                continue
            a, b = j["parent"], j["joint"]
            ax.plot([cols[f"origin_{a}_x"][i] + dx, cols[f"origin_{b}_x"][i] + dx],
                    [cols[f"origin_{a}_z"][i], cols[f"origin_{b}_z"][i]], color="tab:blue", lw=1.2)
        points = [n[len("point_"):-2] for n in cols if n.startswith("point_") and n.endswith("_x")]
        ax.plot([cols[f"point_{p}_x"][i] + dx for p in points], [cols[f"point_{p}_z"][i] for p in points], ".",
                color="tab:blue", ms=3)
        ax.plot(cols["com_x"][i] + dx, cols["com_z"][i], "o", color="tab:red", ms=4)
        for p in forces:
            fx, fz = cols[f"force_{p}_x"][i], cols[f"force_{p}_z"][i]
            if math.isfinite(fz) and fz > 1.0:
                x0, z0 = cols[f"point_{p}_x"][i] + dx, cols[f"point_{p}_z"][i]
                ax.annotate("", xy=(x0 + fx / 2000.0, z0 + fz / 2000.0), xytext=(x0, z0),
                            arrowprops=dict(arrowstyle="->", color="tab:green", lw=1))
        ax.text(k * shift, -0.08, f"{t[i]:.2f} s", ha="center", fontsize=7)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_ylabel("z (m)")
    ax.set_title("side view (x right, z up; CoM red, ground forces green, 1 m = 2000 N)", fontsize=9)


def headline(summary, cols):
    t = cols["time"]
    rows = finite_rows(cols, "com_z")
    z0 = cols["com_z"][rows[0]]
    top = max(rows, key=lambda i: cols["com_z"][i])
    out = {"com_start_z_m": z0, "com_peak_z_m": cols["com_z"][top], "com_rise_m": cols["com_z"][top] - z0,
           "com_peak_time_s": t[top]}
    # take-off: the centre of mass' upward speed over the first sample interval of the first phase
    # without contact forces that follows one with them (a jump's take-off velocity)
    forces = [n for n in cols if n.startswith("force_") and n.endswith("_z")]
    phase = [int(p) for p in cols["phase"]]
    grounded = {p: any(math.isfinite(cols[f][i]) for f in forces for i in range(len(t)) if phase[i] == p)
                for p in set(phase)}
    for p in sorted(grounded):
        if p > 0 and grounded.get(p - 1) and not grounded[p]:
            i = phase.index(p)
            out["takeoff_time_s"] = t[i]
            out["takeoff_com_speed_z_m_s"] = (cols["com_z"][i + 1] - cols["com_z"][i]) / (t[i + 1] - t[i])
            break
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("result")
    ap.add_argument("png")
    ap.add_argument("--title", default=None)
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--joints", default=None, help="joints whose net torques to plot (default: the 6 largest peaks)")
    a = ap.parse_args()
    if not 2 <= a.frames <= 40:
        sys.exit(f"--frames: expected 2..40, got {a.frames}")
    summary, cols = read_result(a.result)
    peaks = summary["body"]["peak_net_torques"]
    if a.joints:
        joints = a.joints.split(",")
        unknown = [j for j in joints if j not in {p["joint"] for p in peaks}]
        if unknown:
            sys.exit(f"--joints: not joints of the model: {', '.join(unknown)}")
    else:
        actuated = [p for p in peaks if p["fraction_of_limit"] is not None]
        joints = [p["joint"] for p in sorted(actuated, key=lambda p: -abs(p["peak"]))[:6]]
    prefix = "tau_net_" if any(n.startswith("tau_net_") for n in cols) else "tau_"

    fig = plt.figure(figsize=(11, 9))
    grid = fig.add_gridspec(3, 2, height_ratios=[1.3, 1, 1])
    stick_figures(fig.add_subplot(grid[0, :]), summary, cols, a.frames)
    t = cols["time"]
    ax = fig.add_subplot(grid[1, 0])
    for j in joints:
        name = prefix + j if prefix + j in cols else "tau_" + j
        rows = finite_rows(cols, name)
        ax.plot([t[i] for i in rows], [cols[name][i] for i in rows], lw=1, label=j)
    mark_phases(ax, summary)
    ax.set_ylabel("net torque (N m)")
    ax.legend(fontsize=6, ncol=2)
    ax = fig.add_subplot(grid[1, 1])
    for side in ("right", "left"):
        names = [n for n in cols if n.startswith(f"force_{side}_") and n.endswith("_z")]
        if names:
            total = [sum(cols[n][i] if math.isfinite(cols[n][i]) else 0.0 for n in names) for i in range(len(t))]
            ax.plot(t, total, lw=1, label=f"{side} foot F_z")
    mark_phases(ax, summary)
    ax.set_ylabel("vertical ground force (N)")
    ax.legend(fontsize=7)
    ax = fig.add_subplot(grid[2, 0])
    rows = finite_rows(cols, "com_z")
    ax.plot([t[i] for i in rows], [cols["com_z"][i] for i in rows], color="tab:red", lw=1)
    mark_phases(ax, summary)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("centre of mass z (m)")
    ax = fig.add_subplot(grid[2, 1])
    ranked = sorted([p for p in peaks if p["fraction_of_limit"] is not None], key=lambda p: -p["fraction_of_limit"])[:10]
    ax.barh([p["joint"] for p in ranked][::-1], [p["fraction_of_limit"] for p in ranked][::-1], color="tab:purple")
    ax.set_xlabel("peak |net torque| / limit")
    ax.tick_params(axis="y", labelsize=6)
    fig.suptitle(a.title or os.path.basename(os.path.normpath(a.result)))
    fig.tight_layout()
    tmp = a.png + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, a.png)
    print(json.dumps(headline(summary, cols), indent=2))


if __name__ == "__main__":
    main()
