#!/usr/bin/python3
"""Peer for bench/optim.sh: DEAP's NSGA-II driving a SciPy (solve_ivp) model
of the EIDV problem of SPEC 6 at one speed, with the budget of ours
(population x generations), on N worker processes.

The model restates models/eidv.c + models/chain.c (SPEC 1-3): barrier ->
extended Voigt (k2, c2, extended stop) -> bumper -> [structure || integrated
Voigt (k1, c1, integrated stop)] -> vehicle, occupant on a belt with slack.
Every switch (belt slack taken up, extended element leaving / regaining the
barrier, end-stop stages) is a terminal event of solve_ivp, after which the
integration restarts, as our CVODE driver does.  HIC15 uses the exact
window integral on 10 kHz samples, vectorised over window lengths.

Constraints (HIC15 <= 350, deformation <= 0.55 m) are applied the way DEAP
documents it, with tools.DeltaPenalty.  Prints one JSON object: wall time,
evaluations, the feasible non-dominated front and its hypervolume against
the given reference point.

Usage: optim_deap.py [--speed 50] [--pop 100] [--gen 100] [--workers 2]
                     [--seed 1] [--rtol 1e-8] [--check]
"""
import argparse
import json
import math
import multiprocessing
import random
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

G = 9.81
P = dict(m_v=1500.0, m_o=65.7, m_b=50.0, k_o=98.1e3, c_o=2.54e3, slack=0.005,
         k_L=100e3, k_NL=2000e3, k_eqv=441.2e3, d_L=16000.0, d_NL=40.0,
         k_r1=1500e3, k_r2=15e6, s0_i=0.65, s1_i=0.70, s0_e=0.35, s1_e=0.40)
RTOL = 1e-8
ATOL = 1e-10


def stop_force(s, s0, s1):
    if s >= s1:
        return P["k_r1"] * (s1 - s0) + P["k_r2"] * (s - s1)
    if s >= s0:
        return P["k_r1"] * (s - s0)
    return 0.0


def visc_rate(fk, cl, cnl):
    """v with cl v + cnl v^3 = -fk (the free extended element relaxes)."""
    t = -fk
    if t == 0 or (cl <= 0 and cnl <= 0):
        return 0.0
    # Cardano on cnl v^3 + cl v - t = 0 (one real root: monotone)
    if cnl <= 0:
        return t / cl
    p, q = cl / cnl, -t / cnl
    d = math.sqrt(q * q / 4 + p ** 3 / 27)
    return math.copysign(abs(-q / 2 + d) ** (1 / 3), -q / 2 + d) + \
        math.copysign(abs(-q / 2 - d) ** (1 / 3), -q / 2 - d)


def simulate(design, speed_kmh, end_time=0.2, rate=10000.0):
    l1, l2, mu1, mu2 = design
    k1, k2 = l1 * P["k_eqv"], l2 * P["k_eqv"]
    c1l, c1n = mu1 * P["d_L"], mu1 * P["d_NL"]
    c2l, c2n = mu2 * P["d_L"], mu2 * P["d_NL"]
    v0 = speed_kmh / 3.6

    def forces(y, belt, contact):
        xv, vv, xo, vo, xb, vb, sf = y
        if contact:
            s2, s2d = xb, vb
            fk2 = k2 * s2 + stop_force(s2, P["s0_e"], P["s1_e"])
            f2 = fk2 + c2l * s2d + c2n * s2d ** 3
        else:
            fk2 = k2 * sf + stop_force(sf, P["s0_e"], P["s1_e"])
            s2d = visc_rate(fk2, c2l, c2n)
            f2 = 0.0
        d, dd = xv - xb, vv - vb
        fstr = P["k_L"] * d + P["k_NL"] * d ** 3
        f1 = k1 * d + stop_force(d, P["s0_i"], P["s1_i"]) + c1l * dd + c1n * dd ** 3
        rel, relv = xo - xv, vo - vv
        frest = P["k_o"] * (rel - P["slack"]) + P["c_o"] * relv if belt else 0.0
        return f2, s2d, fstr + f1, frest, (c2l * s2d + c2n * s2d ** 3) * s2d, \
            (c1l * dd + c1n * dd ** 3) * dd

    def rhs(t, y, belt, contact):
        f2, s2d, frear, frest, _, _ = forces(y, belt, contact)
        return [y[1], (-frear + frest) / P["m_v"], y[3], -frest / P["m_o"],
                y[5], (frear - f2) / P["m_b"], 0.0 if contact else s2d]

    def ev_belt(t, y, belt, contact):
        return (y[2] - y[0]) - P["slack"]

    def ev_barrier(t, y, belt, contact):
        if contact:
            return forces(y, belt, contact)[0]
        return y[4] - y[6]

    # End-stop stages are kinks, not jumps, of the force: left to the
    # adaptive step (max_step 1 ms), as a SciPy user would.
    def events(belt, contact):
        b = lambda t, y, *_: ev_belt(t, y, belt, contact)
        c = lambda t, y, *_: ev_barrier(t, y, belt, contact)
        b.terminal = c.terminal = True
        # directions: each switch is left in the direction it was entered,
        # so a restart on the switching surface does not fire again
        b.direction = -1 if belt else 1
        c.direction = -1 if contact else 1
        return [b, c]

    n = int(round(end_time * rate)) + 1
    ts = np.arange(n) / rate
    out_t, out_y, modes = [], [], []
    y = np.array([0, v0, 0, v0, 0, v0, 0.0])
    t, belt, contact = 0.0, P["slack"] <= 0, True
    ti = 0
    while t < end_time and ti < n:
        sol = solve_ivp(rhs, (t, end_time), y, method="RK45", rtol=RTOL,
                        atol=ATOL, args=(belt, contact), events=events(belt, contact),
                        dense_output=True, max_step=1e-3)
        t_end = sol.t[-1]
        j = ti
        while j < n and ts[j] <= t_end + 1e-15:
            j += 1
        if j > ti:
            out_t.append(ts[ti:j])
            out_y.append(sol.sol(ts[ti:j]))
            modes += [(belt, contact)] * (j - ti)
        ti = j
        y = sol.y[:, -1].copy()
        if sol.status != 1:
            break
        t = t_end
        # which switch fired: the first event with a crossing
        for k, te in enumerate(sol.t_events):
            if len(te) and abs(te[-1] - t_end) < 1e-12:
                if k == 0:
                    belt = not belt
                elif k == 1:
                    if contact:
                        contact = False
                        y[6] = y[4]
                    else:
                        contact = True
    T = np.concatenate(out_t)
    Y = np.concatenate(out_y, axis=1)
    ao = np.empty(len(T))
    pvisc = np.empty(len(T))
    for i in range(len(T)):
        b, c = modes[i]
        f2, s2d, frear, frest, p2, p1 = forces(Y[:, i], b, c)
        ao[i] = -(-frest / P["m_o"]) / G
        pvisc[i] = p1 + p2
    defo = Y[0] - Y[4]
    return T, ao, defo


def hic(t, a, window):
    I = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(t))])
    dt0 = t[1] - t[0]
    best = 0.0
    for L in range(1, int(round(window / dt0)) + 1):
        dt = t[L:] - t[:-L]
        mean = (I[L:] - I[:-L]) / dt
        v = np.where(mean > 0, dt * np.abs(mean) ** 2.5, 0.0)
        best = max(best, float(v.max()))
    return best


def evaluate(design, speed):
    try:
        T, ao, defo = simulate(design, speed)
        return hic(T, ao, 0.015), float(defo.max())
    except Exception:  # a failed run counts as infeasible
        return 1e6, 1e3


SPEED = 50.0


def eval_ind(ind):
    return evaluate(list(ind), SPEED)


def hypervolume(F, ref):
    pts = sorted((f for f in F if f[0] < ref[0] and f[1] < ref[1]))
    hv, best = 0.0, ref[1]
    for f0, f1 in pts:
        if f1 < best:
            hv += (ref[0] - f0) * (best - f1)
            best = f1
    return hv


def nondominated(F):
    keep = []
    for i, a in enumerate(F):
        if not any((b[0] <= a[0] and b[1] <= a[1] and b != a) for b in F):
            if a not in [F[j] for j in keep]:
                keep.append(i)
    return keep


def main():
    global SPEED
    ap = argparse.ArgumentParser()
    ap.add_argument("--speed", type=float, default=50)
    ap.add_argument("--pop", type=int, default=100)
    ap.add_argument("--gen", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--hic-max", type=float, default=350)
    ap.add_argument("--def-max", type=float, default=0.55)
    ap.add_argument("--check", action="store_true",
                    help="print HIC15 and deformation of a few designs")
    a = ap.parse_args()
    SPEED = a.speed
    if a.check:
        for d in ([0.3, 0.1, 2.0, 3.0], [0.1, 0.1, 0.1, 0.1], [0.2, 0.3, 1.0, 5.0]):
            t0 = time.perf_counter()
            h, dm = evaluate(d, a.speed)
            print(json.dumps({"design": d, "hic15": h, "max_deformation_m": dm,
                              "wall_s": time.perf_counter() - t0}))
        return

    from deap import algorithms, base, creator, tools  # noqa: F401
    lo, hi = [0.1, 0.1, 0.1, 0.1], [0.3, 0.3, 2.0, 5.0]
    creator.create("FitnessMin", base.Fitness, weights=(-1.0, -1.0))
    creator.create("Individual", list, fitness=creator.FitnessMin)
    random.seed(a.seed)
    tb = base.Toolbox()
    tb.register("individual", tools.initIterate, creator.Individual,
                lambda: [random.uniform(l, h) for l, h in zip(lo, hi)])
    tb.register("population", tools.initRepeat, list, tb.individual)

    def feasible(ind):
        return ind.fitness.values[0] <= a.hic_max and ind.fitness.values[1] <= a.def_max \
            if ind.fitness.valid else True

    tb.register("evaluate", eval_ind)
    tb.register("mate", tools.cxSimulatedBinaryBounded, low=lo, up=hi, eta=15.0)
    tb.register("mutate", tools.mutPolynomialBounded, low=lo, up=hi, eta=20.0,
                indpb=1.0 / 4)
    tb.register("select", tools.selNSGA2)
    pool = multiprocessing.Pool(a.workers)
    tb.register("map", pool.map)

    def penalised(pop):
        fits = tb.map(tb.evaluate, pop)
        for ind, fit in zip(pop, fits):
            h, d = fit
            viol = max(0.0, h / a.hic_max - 1) + max(0.0, d / a.def_max - 1)
            # DeltaPenalty's rule: infeasible points sit beyond every
            # feasible one, ordered by their distance to feasibility
            ind.fitness.values = (h, d) if viol == 0 else \
                (1e4 * (1 + viol), 1e2 * (1 + viol))
            ind.raw = (h, d)

    t0 = time.perf_counter()
    npop = a.pop - a.pop % 4  # selTournamentDCD needs a multiple of 4
    pop = tb.population(n=npop)
    penalised(pop)
    evals = len(pop)
    pop = tb.select(pop, len(pop))
    for g in range(a.gen):
        off = tools.selTournamentDCD(pop, len(pop))
        off = [tb.clone(i) for i in off]
        for i1, i2 in zip(off[::2], off[1::2]):
            if random.random() <= 0.9:
                tb.mate(i1, i2)
            tb.mutate(i1)
            tb.mutate(i2)
            del i1.fitness.values, i2.fitness.values
        penalised(off)
        evals += len(off)
        pop = tb.select(pop + off, npop)
    wall = time.perf_counter() - t0
    pool.close()
    F = [ind.raw for ind in pop if ind.raw[0] <= a.hic_max and ind.raw[1] <= a.def_max]
    D = [list(ind) for ind in pop if ind.raw[0] <= a.hic_max and ind.raw[1] <= a.def_max]
    keep = nondominated([list(f) for f in F])
    front = sorted([{"design": dict(zip(["lambda1", "lambda2", "mu1", "mu2"], D[i])),
                     "hic15": F[i][0], "max_deformation_m": F[i][1]} for i in keep],
                   key=lambda p: p["hic15"])
    print(json.dumps({"peer": "deap-%s+scipy-%s" % (__import__("deap").__version__,
                                                    __import__("scipy").__version__),
                      "speed_kmh": a.speed, "population": npop, "generations": a.gen,
                      "workers": a.workers, "evaluations": evals, "wall_s": wall,
                      "reference_point": [a.hic_max, a.def_max],
                      "hypervolume": hypervolume([list(f) for f in F],
                                                 (a.hic_max, a.def_max)),
                      "front": front}))


if __name__ == "__main__":
    sys.exit(main())
