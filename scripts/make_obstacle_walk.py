#!/usr/bin/python3
"""Writes problems/data/obstacle_walk_18dof.csv: joint angles of dynamics/models/lower_body_18dof.yaml
for the pants-on-walking-legs study (docs/cloth.md): standing still, a 0.5 s start into gait, then four
strides of 1.1 s whose third one steps over a 0.5 m obstacle (right leg leading in stride 3, left leg
trailing at the start of stride 4).

Run:  /usr/bin/python3 scripts/make_obstacle_walk.py [--out problems/data/obstacle_walk_18dof.csv]

Gait angles (sagittal plane only; hip adduction/rotation and ankle inversion stay 0). The normal-gait
curves are periodic Catmull-Rom interpolations through key values (percent of the gait cycle from
heel strike: angle in degrees) that follow the typical adult curves of Perry J., Burnfield J.M. (2010)
"Gait Analysis: Normal and Pathological Function", 2nd ed., SLACK, ch. 4-5 (hip 30 deg flexion at
initial contact, ~10 deg extension at terminal stance, ~35 deg in mid-swing; knee ~5 deg at initial
contact, ~18 deg loading-response peak, ~60 deg peak in initial swing; ankle ~5 deg plantarflexion in
loading, ~10 deg dorsiflexion in terminal stance, ~18 deg plantarflexion at pre-swing/toe-off); the
same shapes are tabulated by Winter D.A. (2009) "Biomechanics and Motor Control of Human Movement",
4th ed., Wiley, appendix. The numbers below are rounded readings of those typical curves, not data.

Pelvis: 10 deg anterior tilt (the hip angles are relative to the pelvis, as in gait labs), reached
during the 0.5 s start; yaw and roll 0.

Obstacle steps: smooth plateau bumps (smoothstep rise and fall) are added to hip, knee and ankle
flexion of the leading right swing of stride 3 and of the trailing left swing that follows (which
rises earlier, starting right behind the obstacle), and the stance ankle plantarflexes 25 deg (the
stance foot rises on its toes) while the other leg crosses. The obstacle (0.05 m deep) stands midway
between the trailing left toe and the leading right heel at the right foot's landing; the script checks
that every foot point is above 0.5 m while over it and prints the margins. The obstacle swings reach
27 deg of ankle dorsiflexion (7 deg past the AAOS range of the model) and 135 deg of left knee flexion.

Global DOF: pelvis_tz keeps the lowest point of the feet in stance (by gait phase; heel strike to
toe-off at 62 %) on the ground (z = 0) at every instant, and pelvis_tx advances so that this point does
not slide: the walk is kinematically consistent with the ground, not a dynamic prediction.
"""
import argparse

import numpy as np

# lower_body_18dof geometry (de Leva 1996 lengths, as in the model file)
THIGH, SHANK, HIP_Y, HIP_Z0 = 0.4222, 0.434, 0.085, 0.9241
FOOT_POINTS = np.array([[-0.04, -0.0679], [0.2081, -0.0679], [0.136, -0.0679], [0.11, -0.0679]])  # heel, toe, met1, met5

# key values (percent of cycle, degrees)
HIP = [(0, 30), (12, 25), (30, 10), (50, -10), (62, 0), (75, 25), (87, 35), (100, 30)]
KNEE = [(0, 5), (15, 18), (40, 4), (55, 15), (62, 38), (72, 60), (85, 35), (95, 8), (100, 5)]
ANKLE = [(0, 0), (7, -5), (30, 5), (45, 10), (55, 0), (62, -18), (72, -2), (85, 2), (100, 0)]

START, STRIDE, STRIDES, RATE = 0.5, 1.1, 4, 100.0
OBSTACLE_HEIGHT, OBSTACLE_DEPTH = 0.5, 0.05
PELVIS_TILT = 10.0  # deg anterior pelvic tilt (the hip angles are relative to the pelvis)
# obstacle bumps (deg) added during the swing: plateau windows (percent of the swinging leg's cycle:
# rise start, rise end, fall start, fall end)
BUMPS = {"hip": (70.0, (58, 72, 88, 100)), "knee": (70.0, (58, 66, 78, 96)), "ankle": (25.0, (58, 66, 85, 98))}
# the trailing leg starts right behind the obstacle, so it has to rise earlier
TRAIL_BUMPS = {"hip": (70.0, (56, 68, 86, 100)), "knee": (74.8, (54, 58, 76, 96)), "ankle": (25.0, (56, 62, 85, 98))}
# the stance leg rises on its toes (ankle plantarflexion, deg) while the other leg crosses: both legs
# in their cycle 3, stance phase
STANCE_RISE = (-25.0, (6, 18, 42, 54))


def periodic_curve(keys, phase):
    """Periodic Catmull-Rom spline through (percent, value) keys; phase in [0, 1)."""
    p = np.array([k[0] for k in keys[:-1]], float) / 100.0  # last key repeats the first
    v = np.radians([k[1] for k in keys[:-1]])
    n = len(p)
    x = phase % 1.0
    i = np.searchsorted(p, x, side="right") - 1
    out = np.empty_like(x)
    for k in range(x.size):
        j = i[k]
        t0, t1 = p[j], p[(j + 1) % n] + (1.0 if j + 1 == n else 0.0)
        tm, tp = p[j - 1] - (1.0 if j == 0 else 0.0), p[(j + 2) % n] + (1.0 if j + 2 >= n else 0.0)
        v0, v1, vm, vp = v[j], v[(j + 1) % n], v[j - 1], v[(j + 2) % n]
        m0 = (v1 - vm) / (t1 - tm) * (t1 - t0)
        m1 = (vp - v0) / (tp - t0) * (t1 - t0)
        s = (x[k] - t0) / (t1 - t0)
        out[k] = ((2 * s**3 - 3 * s**2 + 1) * v0 + (s**3 - 2 * s**2 + s) * m0 + (-2 * s**3 + 3 * s**2) * v1
                  + (s**3 - s**2) * m1)
    return out


def smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def plateau(cycle_time, window):
    """Smooth plateau over part of one leg's cycle (cycle_time in cycles from its heel strike)."""
    f = (cycle_time % 1.0) * 100.0
    a, b, c, d = window
    return smoothstep((f - a) / (b - a)) * (1.0 - smoothstep((f - c) / (d - c)))


def blend_in(t):
    """Smooth 0 -> 1 over the start (standing into gait)."""
    return smoothstep(t / START)


def leg_angles(t, offset, bump_cycle, bumps):
    """hip, knee, ankle (rad) of one leg; offset = cycle fraction of its heel strike after the right's."""
    g = (t - START) / STRIDE
    cyc = g - offset  # cycles since this leg's first heel strike
    blend = blend_in(t)
    ph = np.where(t < START, -offset, cyc) % 1.0
    hip, knee, ankle = (blend * periodic_curve(c, ph) for c in (HIP, KNEE, ANKLE))
    inside = (cyc >= bump_cycle) & (cyc < bump_cycle + 1)
    out = []
    for name, value in (("hip", hip), ("knee", knee), ("ankle", ankle)):
        size, window = bumps[name]
        out.append(value + np.radians(size) * np.where(inside, plateau(cyc, window), 0.0))
    rise = (cyc >= 3) & (cyc < 4)
    out[2] = out[2] + np.radians(STANCE_RISE[0]) * np.where(rise, plateau(cyc, STANCE_RISE[1]), 0.0)
    return out


def foot_points(hip, knee, ankle, tilt):
    """Sagittal foot points (x forward, z up) relative to the hip centre, shape (time, 4, 2); tilt is
    the pelvis pitch (rad, anterior positive)."""
    hip = hip - tilt  # thigh angle from the vertical
    kx, kz = THIGH * np.sin(hip), -THIGH * np.cos(hip)
    s = hip - knee
    ax, az = kx + SHANK * np.sin(s), kz - SHANK * np.cos(s)
    a = s + ankle  # foot pitch, toes up positive
    px = FOOT_POINTS[:, 0][None, :] * np.cos(a)[:, None] - FOOT_POINTS[:, 1][None, :] * np.sin(a)[:, None]
    pz = FOOT_POINTS[:, 0][None, :] * np.sin(a)[:, None] + FOOT_POINTS[:, 1][None, :] * np.cos(a)[:, None]
    return np.stack([ax[:, None] + px, az[:, None] + pz], axis=-1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="problems/data/obstacle_walk_18dof.csv")
    args = ap.parse_args()
    t = np.arange(0.0, START + STRIDES * STRIDE + 1e-9, 1.0 / RATE)
    # the right leg bumps in its cycle 2 (the swing of stride 3); the left leg's cycles count from its
    # heel strike half a cycle earlier, so its cycle 3 swings at right phase 0.08-0.5 of stride 4, just
    # after the right foot has landed beyond the obstacle
    rh, rk, ra = leg_angles(t, 0.0, 2, BUMPS)
    lh, lk, la = leg_angles(t, -0.5, 3, TRAIL_BUMPS)
    tilt = np.radians(PELVIS_TILT) * blend_in(t)
    right, left = foot_points(rh, rk, ra, tilt), foot_points(lh, lk, la, tilt)
    both = np.concatenate([right, left], axis=1)  # (time, 8, 2)
    # stance legs by phase (heel strike to toe-off at 62 %); the swing foot does not hold the ground
    g = (t - START) / STRIDE
    stance_r = (t < START) | ((g % 1.0) < 0.62)
    stance_l = (t < START) | (((g + 0.5) % 1.0) < 0.62)
    held = np.where(np.concatenate([np.repeat(stance_r[:, None], 4, 1), np.repeat(stance_l[:, None], 4, 1)], 1),
                    both[:, :, 1], np.inf)
    # pelvis height: the lowest stance-foot point on the ground; pelvis x: that point does not slide
    low = np.argmin(held, axis=1)
    tz = -(HIP_Z0 + both[np.arange(t.size), low, 1])
    tx = np.zeros_like(t)
    for k in range(1, t.size):
        j = low[k - 1]
        tx[k] = tx[k - 1] - (both[k, j, 0] - both[k - 1, j, 0])
    swing_clearance = (HIP_Z0 + tz[:, None] + both[:, :, 1]).min()
    print(f"lowest foot point over the whole walk: {swing_clearance * 1e3:+.1f} mm (0 = on the ground)")
    if swing_clearance < -0.005:
        raise SystemExit("a swing foot goes more than 5 mm into the ground")
    # clearance check: the obstacle stands midway along the right foot's obstacle swing
    world_x = tx[:, None] + both[:, :, 0]
    world_z = HIP_Z0 + tz[:, None] + both[:, :, 1]
    landing = np.argmin(np.abs(g - 3.0))
    obstacle_x = 0.5 * (world_x[landing, 5] + world_x[landing, 0])  # left toe .. right heel
    lo, hi = obstacle_x - OBSTACLE_DEPTH / 2, obstacle_x + OBSTACLE_DEPTH / 2
    over = (world_x >= lo - 1e-9) & (world_x <= hi + 1e-9)
    for name, cols in (("right", slice(0, 4)), ("left", slice(4, 8))):
        zs = np.where(over[:, cols], world_z[:, cols], np.inf)
        m = zs.min()
        print(f"{name} foot: lowest point over the obstacle {m:.3f} m (obstacle {OBSTACLE_HEIGHT} m)")
        if not m > OBSTACLE_HEIGHT:
            raise SystemExit(f"{name} foot does not clear the obstacle")
    print(f"obstacle at x = {obstacle_x:.3f} m (depth {OBSTACLE_DEPTH} m); walk {tx[-1]:.2f} m in {t[-1]:.1f} s; "
          f"peak right hip {np.degrees(rh.max()):.0f} deg, knee {np.degrees(rk.max()):.0f} deg")
    zeros = np.zeros_like(t)
    cols = {"time": t, "pelvis_tx": tx, "pelvis_ty": zeros, "pelvis_tz": tz, "pelvis_rz": zeros, "pelvis_rx": zeros,
            "pelvis_ry": tilt, "right_hip_flexion": rh, "right_hip_adduction": zeros, "right_hip_rotation": zeros,
            "right_knee_flexion": rk, "right_ankle_dorsiflexion": ra, "right_ankle_inversion": zeros,
            "left_hip_flexion": lh, "left_hip_adduction": zeros, "left_hip_rotation": zeros,
            "left_knee_flexion": lk, "left_ankle_dorsiflexion": la, "left_ankle_inversion": zeros}
    with open(args.out, "w") as f:
        f.write(",".join(cols) + "\n")
        for k in range(t.size):
            f.write(",".join(f"{cols[c][k]:.9g}" for c in cols) + "\n")
    print(f"wrote {args.out}: {t.size} samples; obstacle_x {obstacle_x:.4f}")


if __name__ == "__main__":
    main()
