#!/usr/bin/env python3
"""Gain margins of the FnnPidController's loops, linearised about straight driving.

The model is the co-simulation's, linearised: each drive a first-order lag
(T_m = 0.1 s, v_max = 1.5 m/s, slip 0.02), yaw rate (v_r - v_l)/(chi L) (single scene:
chi = 1.05, L = 0.55 m), the controller's three PIDs exactly as in pid.rs (scales, time
scales, first-order derivative filters, the integral of (Ki/tau) e) at the 10 ms
communication step, and the Jacobi coupling's delay: the command computed from the
measurement at t_k acts on the plant from t_(k+1). Output limits, the cross-track
look-ahead and the terrain are left out (the look-ahead is a slow outer loop).

One communication step is a linear map x -> A x of the 14 states; it is built column by
column from the step function and the loop is stable iff the spectral radius of A is < 1.
The gain margin of a gain set K is the largest m such that m*K (all three gains, all three
loops, as the FNN's corrections apply) is still stable.

With `--sensor-delay N` the controller sees the plant N communication steps late (the
Sensors FMU between robot and controller: its one step as an FMU without feedthrough,
plus its `latency` in steps), on top of the command's step.

Usage: tools/gain_margins.py [--sensor-delay N]   (numpy; the test venv has it)
"""
import sys

import numpy as np

DT, SUBSTEPS = 0.01, 50
TM, VMAX, SLIP, CHI, L = 0.1, 1.5, 0.02, 1.05, 0.55
STEER = dict(scale=4.0, tau=0.3, tf=0.05)
SPEED = dict(scale=2.0, tau=0.1, tf=0.02)
K0 = np.array([0.25, 0.65, 0.55])
SENSOR_DELAY = int(sys.argv[sys.argv.index("--sensor-delay") + 1]) if "--sensor-delay" in sys.argv else 0
PLANT = 14  # states without the sensor's queue


def pid(x, e, k, p):
    """x = [integral term, filtered derivative, previous error] (updated in place)."""
    raw = (e - x[2]) / DT
    x[1] += (raw - x[1]) * DT / (p["tf"] + DT)
    x[2] = e
    x[0] += k[1] / p["tau"] * e * DT
    return p["scale"] * (k[0] * e + x[0] + k[2] * p["tau"] * x[1])


def step(x, k):
    # x: v_l, v_r, theta, u_l, u_r (commands in flight), steering pid (3), speed pids (2 x 3),
    # then SENSOR_DELAY samples of (v_l, v_r, theta), oldest first
    x = x.copy()
    seen = x[PLANT:PLANT + 3].copy() if SENSOR_DELAY else x[0:3].copy()
    if SENSOR_DELAY:
        x[PLANT:-3] = x[PLANT + 3:]
        x[-3:] = x[0:3]
    dv = pid(x[5:8], -seen[2], k, STEER)  # theta_ref = 0
    u = [0.0, 0.0]
    for s, ref in enumerate((-dv / 2, dv / 2)):
        u[s] = ref / VMAX + pid(x[8 + 3 * s: 11 + 3 * s], ref - seen[s], k, SPEED)
    h = DT / SUBSTEPS
    for _ in range(SUBSTEPS):  # the plant runs on the command of the previous step
        x[0:2] += (VMAX * (1 - SLIP) * x[3:5] - x[0:2]) / TM * h
        x[2] += (x[1] - x[0]) / (CHI * L) * h
    x[3:5] = u
    return x


def spectral_radius(k):
    n = PLANT + 3 * SENSOR_DELAY
    a = np.column_stack([step(np.eye(n)[i], k) for i in range(n)])
    return max(abs(np.linalg.eigvals(a)))


def gain_margin(k):
    lo, hi = 0.0, 1.0
    while spectral_radius(hi * k) < 1:
        lo, hi = hi, 2 * hi
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if spectral_radius(mid * k) < 1 else (lo, mid)
    return lo


if __name__ == "__main__":
    def show(label, mult):
        k = K0 * np.array(mult)
        m = gain_margin(k)
        print(f"{label:34s} Kp {k[0]:.3f} Ki {k[1]:.3f} Kd {k[2]:.3f}: gain margin {m:4.2f} ({20 * np.log10(m):4.1f} dB)")
    show("base gains (Table 2)", [1, 1, 1])
    for s in (1.0, 1.5, 2.0, 3.0):
        for d in (0.0, 0.05, 0.25):
            show(f"S={s} D={d} at rest (beta=2chi)", [1 + s / 2, 1 + s / 2, 1 + d / 2])
            show(f"S={s} D={d} at the bound", [1 + s, 1 + s, 1 + d])
    # How far Kd alone can rise, and P and I alone.
    for label, axis in (("Kd alone", 2), ("Kp and Ki alone", None)):
        lo, hi = 1.0, 10.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            mult = np.ones(3)
            if axis is None:
                mult[:2] = mid
            else:
                mult[axis] = mid
            lo, hi = (mid, hi) if spectral_radius(K0 * mult) < 1 else (lo, mid)
        print(f"{label}: stable up to {lo:.2f} x base")
