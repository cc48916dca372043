#!/usr/bin/python3
"""Peer for bench/run.sh: the bl model of SPEC 3 in SciPy's solve_ivp
(RK45, rtol 1e-6), sampled at 10 kHz with t_eval, HIC15/HIC36 computed the
same way as crashpulse (cumulative trapezoid, every window of up to 15 / 36
ms, vectorised over window lengths).  Prints us per simulation."""
import sys, time
import numpy as np
from scipy.integrate import solve_ivp

MV, MO, KO, CO, DC, KL, KNL, G = 1500, 65.7, 98.1e3, 2.54e3, 0.005, 100e3, 2000e3, 9.81

def rhs(t, y):
    xv, vv, xo, vo = y
    rel = xo - xv
    fr = KO * (rel - DC) + CO * (vo - vv) if rel >= DC else 0.0
    fs = KL * xv + KNL * xv ** 3 if xv > 0 else 0.0
    return [vv, (-fs + fr) / MV, vo, -fr / MO]

def hic(t, a, w):
    c = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(t))])
    n, dt = len(t), t[1] - t[0]
    best = 0.0
    for k in range(1, int(round(w / dt)) + 1):   # window length k samples
        area = c[k:] - c[:n - k]
        T = k * dt
        m = area / T
        m = m[m > 0]
        if m.size:
            best = max(best, T * float(m.max()) ** 2.5)
    return best

def one(v_kmh):
    v0 = v_kmh / 3.6
    ts = np.arange(2001) / 10000.0
    s = solve_ivp(rhs, (0, 0.2), [0, v0, 0, v0], t_eval=ts, rtol=1e-6)
    y = s.y
    rel = y[2] - y[0]
    fr = np.where(rel >= DC, KO * (rel - DC) + CO * (y[3] - y[1]), 0.0)
    ao = fr / MO / G
    return hic(ts, ao, 0.015), hic(ts, ao, 0.036), y[0].max()

if __name__ == "__main__":
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 5
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        h15, h36, d = one(56 + 1e-3 * (n % 1000))
        n += 1
    wall = time.perf_counter() - t0
    print(f"scipy-bl runs={n} us_per_run={1e6 * wall / n:.1f} hic15_56kmh={h15:.2f} def={d:.4f}")
