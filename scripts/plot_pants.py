#!/usr/bin/python3
"""Resistance torque of the pants about the right knee over time (the Santos paper's Fig. 16) for one
or more `predyn cloth problems/cloth/pants_*.yaml --out DIR` runs, with the right knee angle.

Usage: /usr/bin/python3 scripts/plot_pants.py OUT.png RUN_DIR [RUN_DIR ...]
Reads RUN_DIR/steps.csv (columns time, angle_deg = right knee flexion, resisting_torque_Nm and, if
present, pinch_torque_Nm) and RUN_DIR/summary.json (name, status); a run that stopped early is drawn
up to where it stopped. Where the run has the pinch column, the torque without the part from fabric
pinched between two overlapping bodies is drawn dashed in the same colour (docs/cloth.md). The
obstacle step's peak (tens of N·m, mostly that pinch) dwarfs the normal strides' torque (tenths of
N·m), so a second panel repeats the curves on the range they take where the knee is flexed less
than 65°.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_run(d):
    t, angle, torque, pinch = [], [], [], []
    with open(os.path.join(d, "steps.csv")) as f:
        for row in csv.DictReader(f):
            if row["phase"] != "motion":
                continue
            t.append(float(row["time"]))
            angle.append(float(row["angle_deg"]))
            torque.append(float(row["resisting_torque_Nm"]))
            if row.get("pinch_torque_Nm") not in (None, ""):
                pinch.append(float(row["pinch_torque_Nm"]))
    name, status = os.path.basename(d.rstrip("/")), "?"
    try:
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
            name, status = s.get("name", name), s.get("status", status)
    except OSError:
        pass
    return name, status, t, angle, torque, pinch if len(pinch) == len(t) else None


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    out, dirs = sys.argv[1], sys.argv[2:]
    fig, (ax, axz, ax2) = plt.subplots(3, 1, sharex=True, figsize=(8, 8), gridspec_kw={"height_ratios": [2, 2, 1]})
    knee = None
    normal = []  # torques (with and without the pinch) where the knee is flexed < 65°
    for d in dirs:
        if not os.path.exists(os.path.join(d, "steps.csv")):
            print(f"plot_pants: no steps.csv in {d}, skipped")
            continue
        name, status, t, angle, torque, pinch = read_run(d)
        label = name if status == "done" else f"{name} ({status})"
        line, = ax.plot(t, torque, marker=".", label=label)
        axz.plot(t, torque, marker=".", color=line.get_color())
        normal += [v for v, a in zip(torque, angle) if a < 65.0 and math.isfinite(v)]
        if pinch is not None and any(p != 0.0 for p in pinch):
            without = [a - b for a, b in zip(torque, pinch)]
            ax.plot(t, without, ls="--", color=line.get_color(),
                    label=f"{name}, without fabric pinched between the bodies")
            axz.plot(t, without, ls="--", color=line.get_color())
            normal += [v for v, a in zip(without, angle) if a < 65.0 and math.isfinite(v)]
        knee = (t, angle)
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_ylabel("resistance torque, right knee (N·m)")
    ax.set_title("Pants on walking legs: 4 strides, the 3rd over a 0.5 m obstacle")
    ax.legend()
    axz.axhline(0, color="0.6", lw=0.8)
    if normal:
        lo, hi = min(normal), max(normal)
        pad = 0.15 * max(hi - lo, 1e-3)
        axz.set_ylim(lo - pad, hi + pad)
    axz.set_ylabel("same, knee < 65° range (N·m)")
    if knee:
        ax2.plot(knee[0], knee[1], color="k")
    ax2.set_ylabel("right knee flexion (deg)")
    ax2.set_xlabel("time (s)")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    tmp = out + ".tmp" + os.path.splitext(out)[1]  # keeps OUT's extension, which picks the format
    fig.savefig(tmp, dpi=120)
    os.replace(tmp, out)  # never leave a half-written figure
    print(f"plot_pants: wrote {out}")


if __name__ == "__main__":
    main()
