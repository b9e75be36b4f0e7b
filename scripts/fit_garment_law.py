#!/usr/bin/python3
"""Fits a garment's resistance about a joint, from a `predyn cloth` run, to a smooth passive-torque law
for `predyn walk --garment` (dynamics/passive_torque.hpp, problems/common/passive_torque_file.hpp).

The garment run writes per step the time and the resisting torque R (positive when it opposes rotation
about +axis, docs/cloth.md); the joint angle θ(t) comes from the motion file the run followed. In the
joint's own convention the passive torque is τ_p = −R. The law is least squares on the motion steps:

    τ_p(θ, θ̇) = Σ_{i=0..d} a_i θ^i + b θ̇      on the fitted angle range (linear beyond it),

and is written for every joint named by --joints (the same garment on both legs, mirrored).

Usage:
  /usr/bin/python3 scripts/fit_garment_law.py STEPS_CSV MOTION_CSV --joint right_knee_flexion \
      --joints right_knee_flexion left_knee_flexion --degree 4 --name "cotton pants 2 mm" --out LAW.yaml
"""
import argparse
import csv
import os
import sys
import tempfile

import numpy as np


def fail(message):
    print(f"fit_garment_law: error: {message}", file=sys.stderr)
    sys.exit(2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("steps", help="steps.csv of a predyn cloth run (columns phase, time, resisting_torque_Nm)")
    ap.add_argument("motion", help="the motion CSV the run followed (time and joint-angle columns, rad)")
    ap.add_argument("--joint", required=True, help="the joint whose axis the run's torque is about")
    ap.add_argument("--joints", nargs="+", help="joints to write the law for (default: --joint)")
    ap.add_argument("--degree", type=int, default=4, help="polynomial degree in the angle (default 4)")
    ap.add_argument("--no-damping", action="store_true", help="fit the angle law only")
    ap.add_argument("--without-pinch", action="store_true",
                    help="fit the torque less its part from fabric pinched between two overlapping bodies "
                         "(column pinch_torque_Nm; docs/cloth.md)")
    ap.add_argument("--name", default="garment", help="name written into the law file")
    ap.add_argument("--out", required=True, help="law file to write (YAML)")
    a = ap.parse_args()
    if not 0 <= a.degree <= 7:
        fail(f"--degree must lie in [0, 7], got {a.degree}")

    try:
        with open(a.steps, newline="") as f:
            rows = [r for r in csv.DictReader(f) if r.get("phase") == "motion"]
    except OSError as e:
        fail(f"{a.steps}: {e.strerror}")
    if len(rows) < a.degree + 3:
        fail(f"{a.steps}: {len(rows)} motion steps, too few for a degree-{a.degree} fit")
    try:
        t = np.array([float(r["time"]) for r in rows])
        resisting = np.array([float(r["resisting_torque_Nm"]) for r in rows])
        if a.without_pinch:
            resisting -= np.array([float(r["pinch_torque_Nm"]) for r in rows])
    except (KeyError, ValueError, TypeError) as e:
        columns = "time, resisting_torque_Nm" + (" and pinch_torque_Nm" if a.without_pinch else "")
        fail(f"{a.steps}: expected numeric columns {columns} ({e})")
    try:
        motion = np.genfromtxt(a.motion, delimiter=",", names=True)
    except OSError as e:
        fail(f"{a.motion}: {e}")
    if a.joint not in motion.dtype.names or "time" not in motion.dtype.names:
        fail(f"{a.motion}: expected columns time and {a.joint}")
    theta = np.interp(t, motion["time"], motion[a.joint])
    rate = np.interp(t, motion["time"], np.gradient(motion[a.joint], motion["time"]))
    tau = -resisting  # in the joint's convention: the garment's torque on the joint

    A = np.vander(theta, a.degree + 1, increasing=True)
    if not a.no_damping:
        A = np.column_stack([A, rate])
    coef, *_ = np.linalg.lstsq(A, tau, rcond=None)
    fit = A @ coef
    rms = float(np.sqrt(np.mean((fit - tau) ** 2)))
    r2 = 1.0 - float(np.sum((fit - tau) ** 2) / max(np.sum((tau - tau.mean()) ** 2), 1e-300))
    angles = coef[: a.degree + 1]
    damping = 0.0 if a.no_damping else float(coef[-1])
    lo, hi = float(theta.min()), float(theta.max())

    lines = [
        f"# Passive-torque law of {a.name}, fitted by scripts/fit_garment_law.py (least squares on {len(t)} steps)",
        f"#   from {os.path.relpath(a.steps)} (resisting torque about {a.joint}"
        f"{', less fabric pinched between two bodies' if a.without_pinch else ''}) and {os.path.relpath(a.motion)}.",
        f"#   tau_p = sum_i a_i theta^i + b theta_dot on [{np.degrees(lo):.1f}, {np.degrees(hi):.1f}] deg, linear beyond;",
        f"#   fit RMS {rms:.3f} N m, R^2 {r2:.3f}; data range {tau.min():.2f} .. {tau.max():.2f} N m.",
        f"name: {a.name}",
        "laws:",
    ]
    for j in a.joints or [a.joint]:
        lines += [
            f"  - joint: {j}",
            "    reference_angle: 0.0",
            "    angle_coefficients: [" + ", ".join(f"{c:.9g}" for c in angles) + "]",
            f"    damping: {damping:.9g}",
            f"    angle_range: [{lo:.9g}, {hi:.9g}]",
        ]
    text = "\n".join(lines) + "\n"
    d = os.path.dirname(os.path.abspath(a.out))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".law_", suffix=".yaml")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, a.out)
    print(f"fit_garment_law: {a.out}: RMS {rms:.3f} N m, R^2 {r2:.3f}, damping {damping:.3g} N m s/rad")


if __name__ == "__main__":
    main()
