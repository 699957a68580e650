#!/usr/bin/env python3
"""The valve emergency opening (zeta=0.39, delta=3, beta=3, q=5, e=0.9, T=100) with SciPy's
solve_ivp, RK45 and DOP853 at rtol=1e-8, atol=1e-10, with the same impact handling as
prv-integrate: a terminal impact event (y1 falling through 0), the impact law y2 <- -e*y2
(Eqs 22-24), the seated mode (y1 = y2 = 0, y3' = beta*q) with a re-opening event (y3 - delta
rising) when the rebound vanishes and the net force keeps the disc closed.

Prints wall time (best of 3), right-hand-side evaluations, impacts and the last impact time for
each method. Compare with `cargo bench --bench integrators -- valve_emergency_opening`.

Run: python3 benches/scipy_valve.py
"""
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

ZETA, DELTA, BETA, Q, E = 0.39, 3.0, 3.0, 5.0, 0.9
T_END = 100.0
RTOL, ATOL = 1e-8, 1e-10


def s(u):
    return math.copysign(math.sqrt(abs(u)), u)


def free(t, y):
    return [y[1], -2.0 * ZETA * y[1] - (y[0] + DELTA) + y[2], BETA * (Q - y[0] * s(y[2]))]


def seated(t, y):
    return [0.0, 0.0, BETA * Q]


def impact(t, y):
    return y[0]


impact.terminal = True
impact.direction = -1


def reopen(t, y):
    return y[2] - DELTA


reopen.terminal = True
reopen.direction = 1


def run(method):
    t, y, mode = 0.0, np.array([0.0, 0.0, DELTA]), "free"
    nfev, impacts, last_impact = 0, 0, float("nan")
    while t < T_END:
        if mode == "free":
            sol = solve_ivp(free, (t, T_END), y, method=method, rtol=RTOL, atol=ATOL, events=impact)
        else:
            sol = solve_ivp(seated, (t, T_END), y, method=method, rtol=RTOL, atol=ATOL, events=reopen)
        nfev += sol.nfev
        if sol.status == 1:  # event
            ev = sol.t_events[0][0]
            ye = sol.y_events[0][0].copy()
            t = ev
            if mode == "free":
                impacts += 1
                last_impact = ev
                rebound = -E * min(ye[1], 0.0)
                ye[0] = 0.0
                if rebound <= 0.0 and ye[2] - DELTA <= 0.0:
                    ye[1] = 0.0
                    mode = "seated"
                else:
                    ye[1] = rebound
            else:
                mode = "free"
            y = ye
        else:
            t = sol.t[-1]
            y = sol.y[:, -1]
    return nfev, impacts, last_impact


if __name__ == "__main__":
    for method in ["RK45", "DOP853"]:
        best = float("inf")
        for _ in range(3):
            t0 = time.perf_counter()
            nfev, impacts, last = run(method)
            best = min(best, time.perf_counter() - t0)
        print(f"scipy {method}: {best * 1e3:.1f} ms, {nfev} rhs evaluations, {impacts} impacts, last impact t = {last:.9f}")
