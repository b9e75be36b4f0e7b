#!/usr/bin/python3
"""Compares a predicted walk without and with a garment's passive-torque law (`predyn walk --garment`).

usage: /usr/bin/python3 scripts/plot_garment_walk.py BARE/solution.csv DRESSED/solution.csv LAW.yaml OUTPNG

Plots, over time, the right knee's angle and the torque its muscles produce in both walks, and the
garment's torque on that knee along the dressed walk, τ_p(θ, θ̇) from the law file (the form of
dynamics/passive_torque.hpp: polynomial in θ on the fitted range, linear beyond, plus damping·θ̇).
Prints the largest changes of every joint's angle and torque. Run with Debian's /usr/bin/python3.
"""
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def fail(message):
    print(f"plot_garment_walk: error: {message}", file=sys.stderr)
    sys.exit(2)


def read_law(path, joint):
    """The law of `joint` from a passive-torque file (the plain layout fit_garment_law.py writes)."""
    law, current = None, None
    try:
        lines = open(path).read().splitlines()
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    for line in lines:
        s = line.split("#")[0].strip()
        if s.startswith("- joint:"):
            current = {"joint": s.split(":", 1)[1].strip()}
            if current["joint"] == joint:
                law = current
        elif current is not None and ":" in s:
            key, value = (x.strip() for x in s.split(":", 1))
            current[key] = value
    if law is None:
        fail(f"{path}: no law for {joint}")
    numbers = lambda v: [float(x) for x in v.strip("[]").split(",")]  # noqa: E731
    return (float(law.get("reference_angle", 0)), numbers(law["angle_coefficients"]), float(law.get("damping", 0)),
            numbers(law["angle_range"]) if "angle_range" in law else [-1e9, 1e9])


def passive(law, theta, rate):
    ref, coef, damping, (lo, hi) = law
    inside = np.clip(theta, lo, hi)
    x = inside - ref
    p = np.polynomial.polynomial.polyval(x, coef)
    dp = np.polynomial.polynomial.polyval(x, np.polynomial.polynomial.polyder(coef)) if len(coef) > 1 else 0 * x
    return p + dp * (theta - inside) + damping * rate


def main():
    if len(sys.argv) != 5:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    bare_path, dressed_path, law_path, out = sys.argv[1:]
    try:
        bare = np.genfromtxt(bare_path, delimiter=",", names=True)
        dressed = np.genfromtxt(dressed_path, delimiter=",", names=True)
    except OSError as e:
        fail(str(e))
    if bare.shape != dressed.shape:
        fail("the two walks have different samples (same stage files and distance needed)")
    joint = "right_knee_flexion"
    law = read_law(law_path, joint)
    t = dressed["time"]
    garment = passive(law, dressed["q_" + joint], dressed["qd_" + joint])

    names = [n[2:] for n in dressed.dtype.names if n.startswith("q_") and not n.startswith("q_pelvis")]
    print("largest change with the garment (dressed − bare):")
    for n in names:
        dq = np.abs(dressed["q_" + n] - bare["q_" + n]).max()
        dt = np.abs(dressed["tau_" + n] - bare["tau_" + n]).max()
        print(f"  {n:<26} angle {np.degrees(dq):8.4f} deg   muscle torque {dt:7.3f} N m")
    print(f"  garment torque on {joint}: {garment.min():.2f} .. {garment.max():.2f} N m")

    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    ax[0].plot(t, np.degrees(bare["q_" + joint]), "k-", label="without")
    ax[0].plot(t, np.degrees(dressed["q_" + joint]), "r--", label="with the garment")
    ax[0].set_ylabel("right knee flexion (deg)")
    ax[0].legend()
    ax[1].plot(t, bare["tau_" + joint], "k-", label="without")
    ax[1].plot(t, dressed["tau_" + joint], "r--", label="with the garment")
    ax[1].set_ylabel("knee muscle torque (N m)")
    ax[1].legend()
    ax[2].plot(t, garment, "tab:purple")
    ax[2].axhline(0, color="0.6", lw=0.8)
    ax[2].set_ylabel("garment torque on the knee (N m)")
    ax[2].set_xlabel("time (s)")
    fig.suptitle(f"Predicted walk with and without {os.path.basename(law_path)}")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(out)), suffix=".png")
    os.close(fd)
    fig.savefig(tmp, format="png", dpi=110)
    os.replace(tmp, out)
    print(f"plot_garment_walk: wrote {out}")


if __name__ == "__main__":
    main()
