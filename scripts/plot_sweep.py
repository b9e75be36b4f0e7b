#!/usr/bin/python3
"""Plots of a sweep's headline figures against its parameters.

    /usr/bin/python3 scripts/plot_sweep.py DIR [--out PLOTS_DIR]

DIR is a sweep folder (`predyn sweep ... --out DIR`, or `--collect DIR`): its sweep.json names the
parameters, cases.csv holds one row a case. One PNG a headline figure (objective, solve time and
the task's figures), one panel a parameter on the x axis (of fields varied together, the first
numeric one); the cases that share the other parameters' values are joined by a line (categorical
fields, e.g. model.sex, and the other panels' parameters with few values); failed cases are red
crosses.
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

FIXED = ["status", "exit_code", "objective", "iterations", "solve_time_s", "process_time_s",
         "max_violation", "worst_constraint", "failure"]


def number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--out", help="folder of the PNGs (default DIR/plots)")
    a = ap.parse_args()
    with open(os.path.join(a.dir, "sweep.json")) as f:
        manifest = json.load(f)
    with open(os.path.join(a.dir, "cases.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print("plot_sweep: no cases")
        return 0
    params = manifest["parameters"]
    columns = list(rows[0].keys())
    headline = ["objective", "solve_time_s"] + [c for c in columns if c not in FIXED and c not in params and c != "id"]
    numeric = [p for p in params if all(number(r[p]) is not None for r in rows)]
    groups = manifest.get("groups") or [[p] for p in params]
    axes_of = [next((f for f in g if f in numeric), g[0]) for g in groups]
    categorical = [p for p in params if p not in numeric]
    out = a.out or os.path.join(a.dir, "plots")
    os.makedirs(out, exist_ok=True)
    made = 0
    for h in headline:
        if not any(number(r.get(h)) is not None for r in rows):
            continue
        xs = [a for a in axes_of if len({r[a] for r in rows}) > 1] or axes_of[:1]  # a fixed value is no axis
        fig, axes = plt.subplots(1, len(xs), figsize=(4.6 * len(xs), 3.6), squeeze=False)
        for ax, x in zip(axes[0], xs):
            few = [p for p in categorical if p != x] + [a for a in axes_of if a != x and len({r[a] for r in rows}) <= 6]
            groups = {}
            for r in rows:
                key = tuple((p, r[p]) for p in few)
                groups.setdefault(key, []).append(r)
            for key, members in sorted(groups.items()):
                ok = [m for m in members if m["status"] == "solved" and number(m.get(h)) is not None]
                ok.sort(key=lambda m: number(m[x]) if number(m[x]) is not None else m[x])
                label = ", ".join(f"{p.split('.')[-1]}={v}" for p, v in key) or None
                xv = [number(m[x]) if x in numeric else m[x] for m in ok]
                ax.plot(xv, [number(m[h]) for m in ok], "o-", ms=4, lw=1, label=label)
                bad = [m for m in members if m["status"] != "solved" and number(m.get(h)) is not None]
                if bad:
                    ax.plot([number(m[x]) if x in numeric else m[x] for m in bad], [number(m[h]) for m in bad],
                            "x", color="red", ms=7)
            ax.set_xlabel(x)
            ax.set_ylabel(h)
            ax.grid(alpha=0.3)
            if len(groups) > 1 and len(groups) <= 12:
                ax.legend(fontsize=6)
        fig.suptitle(f"{manifest['name']}: {h} ({len(rows)} cases)", fontsize=9)
        fig.tight_layout()
        safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in h)
        fig.savefig(os.path.join(out, f"sweep_{safe}.png"), dpi=110)
        plt.close(fig)
        made += 1
    print(f"plot_sweep: {made} plots in {out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
