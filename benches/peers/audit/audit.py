#!/usr/bin/env python3
"""An independent audit of prv's numbers at random, seeded parameter points.

Every reference value is computed here from the paper's equations (Kadar & Stepan, Eqs 1-39)
by a method of its own (see ``independent.py``; the simulations use SciPy's solve_ivp with event
location), never from prv's source, and compared with the release binary's ``--format json``
output. The points are drawn with numpy's default_rng(SEED) over the physically meaningful
ranges (zeta 0.05-1.5, delta 1-10, beta 0.1-20, q 0.2-12, tau 0.01-1, phi 5-100, beta and q
log-uniform), plus fixed edge points (next to the Hopf boundary, small beta, large q, delta at
its ends).

Run (about 3 min of CPU; needs numpy and scipy, e.g. in a venv outside the repository):

    cargo build --release -p prv-cli
    python3 -m venv /tmp/audit-venv && /tmp/audit-venv/bin/pip install numpy scipy
    /tmp/audit-venv/bin/python benches/peers/audit/audit.py [--seed N] [--json out.json]

``PRV_BIN`` overrides the binary (default target/release/prv). It prints one markdown row per
compared quantity (points, largest absolute and relative difference, the tolerance, pass/FAIL)
and exits 1 when a row fails. docs/audit.md has the table of a run at the default seed.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile
import tomllib
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import independent as ind  # noqa: E402

SEED = 20261218
ROOT = pathlib.Path(__file__).resolve().parents[3]
PRV = pathlib.Path(os.environ.get("PRV_BIN", ROOT / "target" / "release" / "prv"))
HERE = pathlib.Path(__file__).resolve().parent
WORK = pathlib.Path(tempfile.mkdtemp(prefix="prv-audit-"))


def prv(*args: Any, delta: Optional[float] = None, timeout: float = 300.0) -> Any:
    """``prv --format json [--delta D] ARGS`` parsed (CalledProcessError on a failure,
    TimeoutExpired after ``timeout`` seconds)."""
    head = [str(PRV), "--format", "json"] + (["--delta", repr(float(delta))] if delta is not None else [])
    words = [a if isinstance(a, str) else repr(float(a)) for a in args]
    done = subprocess.run(head + words, capture_output=True, text=True, check=True, timeout=timeout)
    return json.loads(done.stdout)


# --------------------------------------------------------------------------------------------
# The table of compared quantities
# --------------------------------------------------------------------------------------------


@dataclass
class Row:
    section: str
    quantity: str
    tolerance: float
    relative: bool = True
    scaled: bool = False  # the value compared is already a scaled difference (no rel. column)
    points: int = 0
    max_abs: float = 0.0
    max_rel: float = 0.0
    worst: str = ""
    mismatches: List[str] = field(default_factory=list)

    def add(self, mine: float, theirs: float, where: str) -> None:
        """One compared value; the relative difference is |a - b| / max(|a|, |b|, 1e-300)."""
        self.points += 1
        diff = abs(mine - theirs)
        rel = diff / max(abs(mine), abs(theirs), 1e-300)
        measure = rel if self.relative else diff
        if measure > (self.max_rel if self.relative else self.max_abs):
            self.worst = where
        self.max_abs = max(self.max_abs, diff)
        self.max_rel = max(self.max_rel, rel)
        if not measure <= self.tolerance:
            self.mismatches.append(f"{where}: mine {mine!r}, prv {theirs!r}")

    def agree(self, same: bool, where: str, detail: str = "") -> None:
        """One compared discrete value (a count, a class, a sign)."""
        self.points += 1
        if not same:
            self.mismatches.append(f"{where}: {detail}")

    @property
    def passed(self) -> bool:
        return not self.mismatches and self.points > 0


TABLE: List[Row] = []


def row(section: str, quantity: str, tolerance: float, relative: bool = True, scaled: bool = False) -> Row:
    r = Row(section, quantity, tolerance, relative, scaled)
    TABLE.append(r)
    return r


def log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def random_point(rng: np.random.Generator) -> Dict[str, float]:
    return {
        "zeta": float(rng.uniform(0.05, 1.5)),
        "delta": float(rng.uniform(1.0, 10.0)),
        "beta": log_uniform(rng, 0.1, 20.0),
        "q": log_uniform(rng, 0.2, 12.0),
    }


# --------------------------------------------------------------------------------------------
# 1. Equilibria, stability, zeta_min, Hopf points with l1, Bautin points
# --------------------------------------------------------------------------------------------


def edge_points() -> List[Dict[str, float]]:
    """Points at the edges: next to the Hopf boundary (zeta = zeta_min (1 -+ 1e-7)), small beta,
    large q, delta at 1 and 10."""
    out = []
    for q, beta, delta in ((5.0, 0.41, 3.0), (1.0, 12.0, 1.0), (11.0, 3.0, 10.0), (0.3, 0.15, 2.0)):
        zmin = ind.zeta_min(q, beta, delta)
        out += [{"q": q, "beta": beta, "delta": delta, "zeta": zmin * f} for f in (1 - 1e-7, 1 + 1e-7)]
    out += [
        {"q": 5.0, "beta": 0.1, "delta": 3.0, "zeta": 0.05},
        {"q": 0.2, "beta": 0.1, "delta": 10.0, "zeta": 1.5},
        {"q": 12.0, "beta": 20.0, "delta": 1.0, "zeta": 0.05},
        {"q": 100.0, "beta": 20.0, "delta": 3.0, "zeta": 0.39},
        {"q": 12.0, "beta": 1e-3, "delta": 3.0, "zeta": 0.39},
    ]
    return out


def audit_closed_forms(rng: np.random.Generator, n: int) -> None:
    y1_row = row("1", "equilibrium lift y1 (Eq 15)", 1e-13)
    y3_row = row("1", "equilibrium pressure y3 (Eq 15)", 1e-13)
    eig_row = row("1", "eigenvalues of J (Eq 17), |Δλ| / max(1, |λ|)", 1e-12, relative=False, scaled=True)
    h2_row = row("1", "Hurwitz H2 (Eq 19), |ΔH2| / (1 + |H2|)", 1e-12, relative=False, scaled=True)
    zmin_row = row("1", "ζ_min (Eq 20) vs bisection on H2", 1e-11)
    omega_row = row("1", "ω at ζ = ζ_min (√a1)", 1e-11)
    stable_row = row("1", "stable (H2 > 0)", 0.0)
    points = [random_point(rng) for _ in range(n)] + edge_points()
    for p in points:
        where = f"q={p['q']:.6g} β={p['beta']:.6g} ζ={p['zeta']:.9g} δ={p['delta']:.6g}"
        eq = prv("equilibrium", "--q", p["q"], delta=p["delta"])
        y1 = ind.equilibrium_lift(p["q"], p["delta"])
        y1_row.add(y1, eq["y1"], where)
        y3_row.add(y1 + p["delta"], eq["y3"], where)
        st = prv("stability", "--q", p["q"], "--beta", p["beta"], "--zeta", p["zeta"], delta=p["delta"])
        mine = np.sort_complex(np.linalg.eigvals(ind.jacobian(p["q"], p["beta"], p["zeta"], p["delta"])))
        theirs = np.sort_complex(np.array([complex(e["re"], e["im"]) for e in st["eigenvalues"]]))
        for a, b in zip(mine, theirs):
            eig_row.add(0.0, abs(a - b) / max(1.0, abs(a)), where)
        h2 = ind.hurwitz_h2(p["q"], p["beta"], p["zeta"], p["delta"])
        h2_row.add(0.0, abs(h2 - st["h2"]) / (1.0 + abs(h2)), where)
        zmin = ind.zeta_min(p["q"], p["beta"], p["delta"])
        zmin_row.add(zmin, st["zeta_min"], where)
        omega_row.add(ind.critical_frequency(p["q"], p["beta"], zmin, p["delta"]), st["omega"], where)
        stable_row.agree((h2 > 0.0) == st["stable"], where, f"H2 = {h2!r}, prv stable = {st['stable']}")


def audit_hopf(rng: np.random.Generator, n: int) -> None:
    count_row = row("1", "Hopf points in q ∈ [0.1, 20]: count", 0.0)
    q_row = row("1", "Hopf q_cr", 1e-9)
    omega_row = row("1", "Hopf ω", 1e-9)
    l1_row = row("1", "Hopf l1 (Kuznetsov, own derivatives), |l1| > 1e-6", 1e-6)
    kind_row = row("1", "Hopf kind (sign of l1)", 0.0)
    kappa_row = row("1", "amplitude coefficient κ (Eq 21)", 1e-5)
    cases = [random_point(rng) for _ in range(n)]
    # points with Hopf points for sure: zeta below the maximum of zeta_min along q
    cases += [{"zeta": 0.39, "beta": b, "delta": 3.0} for b in (0.41, 6.0, 9.81, 12.0)]
    cases += [{"zeta": float(rng.uniform(0.05, 0.4)), "beta": log_uniform(rng, 0.1, 20.0),
               "delta": float(rng.uniform(1.0, 10.0))} for _ in range(n)]
    for c in cases:
        where = f"ζ={c['zeta']:.6g} β={c['beta']:.6g} δ={c['delta']:.6g}"
        theirs = prv("hopf", "--zeta", c["zeta"], "--beta", c["beta"], delta=c["delta"])
        mine = ind.hopf_points(c["beta"], c["zeta"], c["delta"], 0.1, 20.0)
        count_row.agree(len(mine) == len(theirs), where, f"mine {[h.q for h in mine]}, prv {[h['q'] for h in theirs]}")
        for h, t in zip(mine, sorted(theirs, key=lambda r: r["q"])):
            at = f"{where} q={h.q:.9g}"
            q_row.add(h.q, t["q"], at)
            omega_row.add(h.omega, t["omega"], at)
            if abs(h.l1) > 1e-6:
                l1_row.add(h.l1, t["l1"], at)
                kind = "subcritical" if h.l1 > 0 else "supercritical"
                kind_row.agree(kind == t["kind"], at, f"l1 = {h.l1!r}, prv {t['kind']}")
                kappa_row.add(h.amplitude_coefficient, t["amplitude_coefficient"], at)


def audit_bautin(rng: np.random.Generator, n: int) -> None:
    count_row = row("1", "Bautin points (l1 = 0 on ζ_min = ζ): count", 0.0)
    q_row = row("1", "Bautin q", 1e-8)
    beta_row = row("1", "Bautin β", 1e-8)
    omega_row = row("1", "Bautin ω", 1e-8)
    cases = [(0.39, 3.0)] + [(float(rng.uniform(0.05, 1.5)), float(rng.uniform(1.0, 10.0))) for _ in range(n)]
    for zeta, delta in cases:
        where = f"ζ={zeta:.6g} δ={delta:.6g}"
        theirs = sorted(prv("bautin", "--zeta", zeta, delta=delta), key=lambda r: r["q"])
        mine = sorted(
            (b for b in ind.bautin_points(zeta, delta, 0.1, 300.0) if 1e-3 <= b[1] <= 500.0), key=lambda b: b[0]
        )
        count_row.agree(len(mine) == len(theirs), where, f"mine {mine}, prv {[(t['q'], t['beta']) for t in theirs]}")
        for (q, beta, omega), t in zip(mine, theirs):
            at = f"{where} q={q:.9g}"
            q_row.add(q, t["q"], at)
            beta_row.add(beta, t["beta"], at)
            omega_row.add(omega, t["omega"], at)


# --------------------------------------------------------------------------------------------
# 2. Eq 39, the pipe model's root counts, the boundaries of Eq 56
# --------------------------------------------------------------------------------------------


def audit_frequencies(rng: np.random.Generator, n: int) -> None:
    eq39_row = row("2", "ω1, ω2 vs Eq 39 (own evaluation)", 1e-12)
    contour_row = row("2", "ω1, ω2 vs √a1 at the contour's β1, β2 (not Eq 39)", 1e-9)
    beta_row = row("2", "contour β1, β2 (frequencies' Hopf points)", 1e-8)
    null_row = row("2", "Eq 39 real / null agreement", 0.0)
    cases = [(0.39, 3.0)] + [(float(rng.uniform(0.05, 1.5)), float(rng.uniform(1.0, 10.0))) for _ in range(n)]
    for zeta, delta in cases:
        for rec in prv("frequencies", "--zeta", zeta, "--q", "0.2:12:9", delta=delta):
            q = rec["q"]
            where = f"ζ={zeta:.6g} δ={delta:.6g} q={q:.6g}"
            mine = ind.eq39_frequencies(q, zeta, delta)
            betas = ind.contour_betas(q, zeta, delta)
            null_row.agree((mine is None) == (rec["omega_1"] is None), where, f"mine {mine}, prv {rec['omega_1']}")
            if mine is None or rec["omega_1"] is None:
                continue
            eq39_row.add(mine[0], rec["omega_1"], where)
            eq39_row.add(mine[1], rec["omega_2"], where)
            if len(betas) == 2:
                for b, key, hop in ((betas[0], "omega_1", "hopf_lower"), (betas[1], "omega_2", "hopf_upper")):
                    contour_row.add(ind.critical_frequency(q, b, zeta, delta), rec[key], where)
                    if rec[hop] is not None:
                        beta_row.add(b, rec[hop]["beta"], where)


def pipe_case(rng: np.random.Generator) -> Dict[str, float]:
    return {
        "q": log_uniform(rng, 0.2, 12.0),
        "zeta": float(rng.uniform(0.05, 1.5)),
        "phi": log_uniform(rng, 5.0, 100.0),
        "delta": float(rng.uniform(1.0, 10.0)),
    }


def audit_pipe_chart(rng: np.random.Generator, n: int) -> None:
    count_row = row("2", "pipe DDAE unstable roots (Figs 8, 9), argument principle", 0.0)
    near_row = row("2", "  of which next to the axis (min |F(iω)| < 1e-3), not counted", 0.0)
    run_row = row("2", "pipe-chart runs (exit code 0)", 0.0)
    cases = [{"q": 5.0, "zeta": 0.39, "phi": 48.2, "delta": 3.0}] + [pipe_case(rng) for _ in range(n)]
    for i, c in enumerate(cases):
        taus = sorted(float(t) for t in rng.uniform(0.01, 1.0, 2))
        betas = sorted(log_uniform(rng, 0.1, 20.0) for _ in range(2))
        out = WORK / f"chart{i}"
        try:
            prv("pipe-chart", "--q", c["q"], "--zeta", c["zeta"], "--phi", c["phi"],
                "--tau", f"{taus[0]!r}:{taus[1]!r}:2", "--beta", f"{betas[0]!r}:{betas[1]!r}:2",
                "--out", str(out), delta=c["delta"])
            run_row.agree(True, "")
        except subprocess.CalledProcessError as err:
            run_row.agree(False, f"q={c['q']!r} ζ={c['zeta']!r} φ={c['phi']!r} δ={c['delta']!r}",
                          err.stderr.strip().splitlines()[-1])
            continue
        csv = next(out.glob("pipe_chart_*.csv")).read_text().splitlines()[1:]
        for line in csv:
            tau_s, beta_s, count_s = line.split(",")[:3]
            tau, beta = float(tau_s), float(beta_s)
            where = f"q={c['q']:.6g} ζ={c['zeta']:.6g} φ={c['phi']:.6g} δ={c['delta']:.6g} τ={tau:.6g} β={beta:.6g}"
            mine, closeness = ind.pipe_unstable_roots(c["q"], beta, c["zeta"], c["delta"], tau, c["phi"])
            if closeness < 1e-3:
                near_row.points += 1
                continue
            count_row.agree(count_s == str(mine), where, f"mine {mine}, prv {count_s}")


def audit_pipe_boundaries(rng: np.random.Generator, n: int) -> None:
    beta_row = row("2", "pipe boundary β_cr (Eq 56) vs det M(iω) = 0 in β", 1e-10)
    roots_row = row("2", "pipe boundary β from prv's roots vs det M(iω) = 0", 1e-8)
    imag_row = row("2", "  Im of that β (real at the frequencies of Eq 39)", 1e-12, relative=False, scaled=True)
    side_row = row("2", "root counts below/above a boundary (±2 % in β)", 0.0)
    run_row = row("2", "pipe-boundaries runs (answer within 60 s)", 0.0)
    cases = [pipe_case(rng) for _ in range(n)]
    for i, c in enumerate(cases):
        tau = float(rng.uniform(0.01, 1.0))
        qs = sorted(log_uniform(rng, 0.2, 12.0) for _ in range(2))
        args = ["pipe-boundaries", "--zeta", c["zeta"], "--phi", c["phi"], "--tau", tau,
                "--q", f"{qs[0]!r}:{qs[1]!r}:2", "--beta", "0.1:20:60", "--out", str(WORK / f"pb{i}")]
        try:
            res = prv(*args, delta=c["delta"], timeout=60.0)
            run_row.agree(True, "")
        except subprocess.TimeoutExpired:
            words = " ".join(a if isinstance(a, str) else repr(a) for a in args[:-2])
            run_row.agree(False, f"--delta {c['delta']!r} {words}", "no answer within 60 s")
            continue
        for p in res["points"]:
            where = f"ζ={c['zeta']:.6g} φ={c['phi']:.6g} δ={c['delta']:.6g} τ={tau:.6g} q={p['q']:.6g} branch {p['branch']}"
            freqs = ind.eq39_frequencies(p["q"], c["zeta"], c["delta"])
            omega = freqs[p["branch"] - 1]
            beta = ind.pipe_critical_beta(p["q"], omega, c["zeta"], c["delta"], tau, c["phi"])
            imag_row.add(0.0, abs(beta.imag) / max(1.0, abs(beta)), where)
            beta_row.add(beta.real, p["beta"], where)
            if p["beta_from_roots"] is not None:
                roots_row.add(beta.real, p["beta_from_roots"], where)
            for f, key in ((0.98, "count_below"), (1.02, "count_above")):
                if p[key] is None or not 0.1 <= beta.real * f <= 20.0:
                    continue
                mine, closeness = ind.pipe_unstable_roots(p["q"], beta.real * f, c["zeta"], c["delta"], tau, c["phi"])
                if closeness >= 1e-3:
                    side_row.agree(mine == p[key], f"{where} β×{f}", f"mine {mine}, prv {p[key]}")


# --------------------------------------------------------------------------------------------
# 3. Smooth limit cycles vs a long SciPy simulation
# --------------------------------------------------------------------------------------------


def smooth_rhs(zeta: float, beta: float, q: float, delta: float):
    def f(t, y):
        return [y[1], -2.0 * zeta * y[1] - (y[0] + delta) + y[2], beta * (q - y[0] * math.sqrt(y[2]))]
    return f


def settled_cycle(zeta: float, beta: float, q: float, delta: float, y0: Sequence[float]) -> Tuple[float, float, float]:
    """(period, y1_min, y1_max) of the attractor reached from y0 without the seat: DOP853 at
    rtol 1e-12, in chunks of 400 time units until the last return's maximum and period move by
    less than 1e-9 from the previous chunk's (at most 40 chunks); period from the upward crossings of y2 = 0
    (minima of y1) located by solve_ivp's events, extrema from the events y2 = 0."""
    rhs = smooth_rhs(zeta, beta, q, delta)

    def turn(t, y):
        return y[1]

    y, previous = np.array(y0, dtype=float), None
    for _ in range(40):
        sol = solve_ivp(rhs, (0.0, 400.0), y, method="DOP853", rtol=1e-12, atol=1e-13, events=turn)
        ty, yy = sol.t_events[0], sol.y_events[0]
        rising = [i for i in range(len(ty)) if rhs(0.0, yy[i])[1] > 0.0]  # y2' > 0: minimum of y1
        falling = [i for i in range(len(ty)) if rhs(0.0, yy[i])[1] < 0.0]
        period = ty[rising[-1]] - ty[rising[-2]]
        current = (period, yy[rising[-1]][0], yy[falling[-1]][0])
        y = sol.y[:, -1]
        if previous is not None and all(abs(a - b) < 1e-9 for a, b in zip(current, previous)):
            return current
        previous = current
    raise RuntimeError(f"no settled cycle at ζ={zeta} β={beta} q={q} δ={delta}")


def nontrivial_modulus(point: Dict[str, Any]) -> float:
    """The largest modulus of a cycle's multipliers other than the one nearest 1."""
    mu = sorted((complex(m["re"], m["im"]) for m in point["multipliers"]), key=lambda m: abs(m - 1.0))
    return max(abs(m) for m in mu[1:])


def audit_cycles(rng: np.random.Generator, n: int) -> None:
    period_row = row("3", "stable smooth cycle period (prv cycles vs solve_ivp)", 1e-6)
    max_row = row("3", "stable smooth cycle y1_max", 1e-6)
    min_row = row("3", "stable smooth cycle y1_min", 1e-6, relative=False)
    cases: List[Tuple[float, float, float, float]] = [(0.39, 0.41, 3.0, 4.5748)]
    while len(cases) < n + 1:
        zeta, delta, beta = float(rng.uniform(0.1, 0.6)), float(rng.uniform(1.0, 10.0)), log_uniform(rng, 0.1, 2.0)
        hopf = [h for h in ind.hopf_points(beta, zeta, delta, 0.5, 10.0) if h.l1 < -1e-6]
        if hopf:
            cases.append((zeta, beta, delta, hopf[0].q))
    for i, (zeta, beta, delta, q_cr) in enumerate(cases):
        res = prv("cycles", "--zeta", zeta, "--beta", beta, "--q-min", min(0.5, 0.5 * q_cr),
                  "--q-max", min(12.0, 1.5 * q_cr), "--out", str(WORK / f"cyc{i}"), delta=delta)
        # stable, clear of the seat, and attracting fast enough for a long run to settle to 1e-9
        # (the largest nontrivial multiplier below 0.8); the branch runs up or down in q
        good = [p for p in res["points"] if p["stability"] == "stable" and p["y1_min"] > 0.05 * p["y1_max"]
                and nontrivial_modulus(p) < 0.8]
        for p in (good[len(good) // 3], good[(2 * len(good)) // 3]) if len(good) >= 3 else good:
            where = f"ζ={zeta:.6g} β={beta:.6g} δ={delta:.6g} q={p['q']:.9g}"
            # started at prv's maximum lift over the equilibrium pressure (not on prv's orbit: the
            # run must converge to the attractor, checked chunk by chunk)
            y1 = ind.equilibrium_lift(p["q"], delta)
            period, lo, hi = settled_cycle(zeta, beta, p["q"], delta, [p["y1_max"], 0.0, y1 + delta])
            period_row.add(period, p["period"], where)
            max_row.add(hi, p["y1_max"], where)
            min_row.add(lo, p["y1_min"], where)


# --------------------------------------------------------------------------------------------
# 4. The emergency opening with impacts; the class of safety-map points
# --------------------------------------------------------------------------------------------


def impact_simulation(zeta: float, beta: float, q: float, delta: float, t_end: float, e: float = 0.9,
                      rtol: float = 1e-12) -> Tuple[List[float], np.ndarray, np.ndarray]:
    """The opening (0, 0, delta) with Eqs 22-24: DOP853 free flights stopped at y1 = 0 (falling),
    y2 <- -e y2; the disc rests on the seat (y1 = y2 = 0, y3' = beta q) when the rebound is below
    1e-9 and the pressure force y3 < delta, until y3 = delta. Returns (impact times, dense t, y)."""
    rhs = smooth_rhs_signed(zeta, beta, q, delta)

    def seat(t, y):
        return y[0]

    seat.terminal, seat.direction = True, -1.0
    t, y = 0.0, np.array([0.0, 0.0, delta])
    impacts: List[float] = []
    ts, ys = [np.array([0.0])], [y[:, None]]
    while t < t_end:
        if y[0] <= 0.0 and y[1] <= 1e-9 and y[2] < delta:  # resting on the seat: until y3 = delta
            t_open = t + (delta - y[2]) / (beta * q)
            y = np.array([0.0, 0.0, delta])
            t = t_open
            continue
        sol = solve_ivp(rhs, (t, t_end), y, method="DOP853", rtol=rtol, atol=1e-14, events=seat,
                        dense_output=False, max_step=0.5)
        ts.append(sol.t[1:])
        ys.append(sol.y[:, 1:])
        if sol.status == 1:
            t = float(sol.t_events[0][0])
            y = sol.y_events[0][0].copy()
            impacts.append(t)
            y[0], y[1] = 0.0, -e * y[1]
            if y[1] < 1e-9:
                y[1] = 0.0
        else:
            t = t_end
    return impacts, np.concatenate(ts), np.concatenate(ys, axis=1)


def smooth_rhs_signed(zeta: float, beta: float, q: float, delta: float):
    """Eqs 11-13 with the orifice law's signed root sign(u) sqrt|u| (docs/commands.md)."""
    def f(t, y):
        root = math.copysign(math.sqrt(abs(y[2])), y[2])
        return [y[1], -2.0 * zeta * y[1] - (y[0] + delta) + y[2], beta * (q - y[0] * root)]
    return f


def prv_impact_times(csv: pathlib.Path, zeta: float, delta: float) -> List[float]:
    """Impact times from prv's sampled CSV: between consecutive samples where y1 reaches the seat
    and y2 jumps from negative to non-negative, the root of the second-order Taylor polynomial
    y1 + y2 h + a h^2 / 2 = 0 from the sample before (a = y2' of Eq 12)."""
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    t, y1, y2, y3 = data[:, 0], data[:, 1], data[:, 2], data[:, 3]
    out = []
    for i in np.nonzero((y2[:-1] < 0.0) & (y2[1:] >= 0.0) & (y1[1:] < 1e-3))[0]:
        a = -2.0 * zeta * y2[i] - (y1[i] + delta) + y3[i]
        roots = np.roots([0.5 * a, y2[i], y1[i]]) if abs(a) > 1e-300 else np.array([-y1[i] / y2[i]])
        h = min(r.real for r in roots if abs(r.imag) < 1e-12 and r.real >= -1e-12)
        out.append(float(t[i] + h))
    return out


def audit_impacts(rng: np.random.Generator, n: int) -> None:
    time_row = row("4", "impact times of the opening, first ≤ 8 (prv simulate vs solve_ivp)", 1e-6, relative=False)
    count_row = row("4", "impact count of the opening in [0, 30]", 0.0)
    cases = [(0.39, 3.0, 5.0, 3.0)]
    while len(cases) < n + 1:
        zeta, beta = float(rng.uniform(0.05, 0.5)), log_uniform(rng, 0.5, 20.0)
        q, delta = log_uniform(rng, 0.5, 10.0), float(rng.uniform(1.0, 10.0))
        if len(impact_simulation(zeta, beta, q, delta, 30.0, rtol=1e-9)[0]) >= 3:
            cases.append((zeta, beta, q, delta))
    for i, (zeta, beta, q, delta) in enumerate(cases):
        where = f"ζ={zeta:.6g} β={beta:.6g} q={q:.6g} δ={delta:.6g}"
        out = WORK / f"sim{i}"
        prv("simulate", "--q", q, "--beta", beta, "--zeta", zeta, "--t-end", "30", "--samples", "300001",
            "--out", str(out), delta=delta)
        theirs = prv_impact_times(next(out.glob("simulate_*.csv")), zeta, delta)
        mine = impact_simulation(zeta, beta, q, delta, 30.0)[0]
        # the last impacts of an accumulating sequence are closer than the samples: compare
        # counts only for the separated ones
        separated = [t for k, t in enumerate(mine) if (k + 1 == len(mine) or mine[k + 1] - t > 2e-3)
                     and (k == 0 or t - mine[k - 1] > 2e-3)]
        count_row.agree(abs(len(separated) - len(theirs)) <= 1 or len(separated) == len(mine) == len(theirs),
                        where, f"mine {len(mine)} ({len(separated)} separated), prv {len(theirs)}")
        for a, b in list(zip(separated, theirs))[:8]:
            time_row.add(a, b, f"{where} t={a:.9g}")


def own_class(zeta: float, beta: float, q: float, delta: float) -> str:
    """My reading of the steady-state rule (docs/commands.md, Steady states) on a run of 1000 from
    the opening, with the impacts as the Poincaré section of a motion that impacts: impacts in
    the second half and the intervals between them repeating (to 1e-6) with a period of at most
    32 impacts: chatter (not repeating: irregular); no impacts and the lift within 1e-3 of the
    equilibrium over the last 100: equilibrium; else oscillation."""
    impacts, t, y = impact_simulation(zeta, beta, q, delta, 1000.0, rtol=1e-10)
    late = t >= 500.0
    y1s = y[0, late]
    if any(ti >= 500.0 for ti in impacts):
        gaps = np.diff([ti for ti in impacts if ti >= 500.0])[-80:]
        for period in range(1, 33):
            if len(gaps) > period + 8 and np.max(np.abs(gaps[period:] - gaps[:-period])) < 1e-6:
                return "chatter"
        return "irregular"
    y1_eq = ind.equilibrium_lift(q, delta)
    if np.max(np.abs(y1s[t[late] >= 900.0] - y1_eq)) < 1e-3 * (1.0 + y1_eq):
        return "equilibrium"
    return "oscillation"


def audit_safety_map(rng: np.random.Generator, n: int) -> None:
    class_row = row("4", "safety-map class (own reading of the rule)", 0.0)
    stable_row = row("4", "safety-map linearly_stable (H2 > 0)", 0.0)
    seen: Dict[str, int] = {}
    for i in range(n):
        zeta = float(rng.uniform(0.1, 1.0))
        qs = sorted(log_uniform(rng, 0.5, 12.0) for _ in range(2))
        betas = sorted(log_uniform(rng, 0.1, 15.0) for _ in range(2))
        out = WORK / f"map{i}"
        res = prv("safety-map", "--zeta", zeta, "--q", f"{qs[0]!r}:{qs[1]!r}:2",
                  "--beta", f"{betas[0]!r}:{betas[1]!r}:2", "--out", str(out))
        grid = json.loads(next(p for p in map(pathlib.Path, res["files"]) if p.suffix == ".json").read_text())["grid"]
        for g in grid:
            where = f"ζ={zeta:.6g} q={g['q']:.6g} β={g['beta']:.6g}"
            mine = own_class(zeta, g["beta"], g["q"], 3.0)
            seen[str(g["class"])] = seen.get(str(g["class"]), 0) + 1
            class_row.agree(mine == g["class"], where, f"mine {mine}, prv {g['class']}")
            stable = ind.hurwitz_h2(g["q"], g["beta"], zeta, 3.0) > 0.0
            stable_row.agree(stable == g["linearly_stable"], where, f"mine {stable}, prv {g['linearly_stable']}")
    class_row.quantity += " (" + ", ".join(f"{k} {v}" for k, v in sorted(seen.items())) + ")"


# --------------------------------------------------------------------------------------------
# 5. Physical <-> dimensionless, and the SI margins of the verdict
# --------------------------------------------------------------------------------------------

VALVES = [ROOT / "examples" / "valve.toml", HERE / "valve_heavy_oil.toml", HERE / "valve_small_water.toml"]


def critical_lengths(valve: dict, dims: dict, upto_m: float) -> List[Tuple[float, float]]:
    """(length m, frequency Hz) where det M(i omega_k) = 0 at the valve's beta as the pipe length
    varies: sign changes of Re(beta_cr(tau; omega_k)) - beta on a fine tau grid, bisected, kept
    where Im beta_cr ~ 0 and the value is not a pole (|beta_cr - beta| small after bisection)."""
    pipe, omega_n = valve["pipe"], dims["omega_n_rad_per_s"]
    q, zeta, delta, beta, phi = dims["q"], dims["zeta"], dims["delta"], dims["beta"], dims["phi"]
    freqs = ind.eq39_frequencies(q, zeta, delta) or ()
    tau_max = 2.0 * upto_m * omega_n / pipe["sound_speed"]
    out = []
    for omega in freqs:
        def g(tau: float) -> float:
            return ind.pipe_critical_beta(q, omega, zeta, delta, tau, phi).real - beta
        grid = np.linspace(1e-6, tau_max, 20000)
        vals = [g(t) for t in grid]
        for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
            if (fa < 0) != (fb < 0):
                tau = ind.bisect(g, a, b, tol=1e-15)
                if abs(g(tau)) < 1e-6 * beta:
                    out.append((tau * pipe["sound_speed"] / (2.0 * omega_n), omega * omega_n / (2 * math.pi)))
    return sorted(out)


def audit_convert_and_verdict() -> None:
    dim_row = row("5", "convert: ζ, δ, β, q, τ, φ", 1e-13)
    scale_row = row("5", "convert: ω_n, f_n, z_ref, v_ref, p_ref, Q_ref, z0", 1e-13)
    zmin_row = row("5", "verdict: ζ_min, c_min = 2 m ω_n ζ_min", 1e-10)
    vol_row = row("5", "verdict: stable vessel volumes V(β1), V(β2) (Eq 14)", 1e-8)
    len_row = row("5", "verdict: critical pipe lengths and their frequencies", 1e-8)
    roots_row = row("5", "verdict: unstable roots at the pipe's length", 0.0)
    for path in VALVES:
        valve = tomllib.loads(path.read_text())
        mine = ind.convert(valve)
        theirs = prv("convert", "--config", str(path))
        name = path.name
        for key in ("zeta", "delta", "beta", "q", "tau", "phi"):
            if key in mine:
                dim_row.add(mine[key], theirs["dimensionless"][key], f"{name} {key}")
        for key in ("omega_n_rad_per_s", "natural_frequency_hz", "z_ref_m", "v_ref_m_per_s", "p_ref_pa", "q_ref_m3_per_s"):
            scale_row.add(mine[key], theirs["scales"][key], f"{name} {key}")
        scale_row.add(mine["precompression_m"], theirs["valve"]["precompression_m"], f"{name} precompression")
        verdict = prv("verdict", "--config", str(path))
        q, beta, zeta, delta = mine["q"], mine["beta"], mine["zeta"], mine["delta"]
        zmin = ind.zeta_min(q, beta, delta)
        zmin_row.add(zmin, verdict["zeta_min"], f"{name} zeta_min")
        c_min = 2.0 * valve["mass"] * mine["omega_n_rad_per_s"] * zmin
        zmin_row.add(c_min, verdict["si"]["minimal_damping_n_s_per_m"], f"{name} c_min")
        betas = ind.contour_betas(q, zeta, delta)
        volume = lambda b: valve["bulk_modulus"] * mine["q_ref_m3_per_s"] / (b * mine["omega_n_rad_per_s"] * mine["p_ref_pa"])  # noqa: E731
        if len(betas) == 2:
            vol_row.add(volume(betas[0]), verdict["si"]["stable_vessel_volume_at_least_m3"], f"{name} V(β1)")
            vol_row.add(volume(betas[1]), verdict["si"]["stable_vessel_volume_at_most_m3"], f"{name} V(β2)")
        lengths = verdict.get("pipe_lengths")
        if lengths and "pipe" in valve:
            own = critical_lengths(valve, mine, lengths["searched_to_m"])
            listed = [(c["length_m"], c["frequency_hz"]) for c in lengths["critical_lengths"]]
            len_row.agree(len(own) == len(listed), f"{name} count", f"mine {own}, prv {listed}")
            for (la, fa), (lb, fb) in zip(own, listed):
                len_row.add(la, lb, f"{name} length")
                len_row.add(fa, fb, f"{name} frequency")
            count, closeness = ind.pipe_unstable_roots(q, beta, zeta, delta, mine["tau"], mine["phi"])
            roots_row.agree(count == lengths["unstable_roots_at_length"], name,
                            f"mine {count} (min |F| {closeness:.2g}), prv {lengths['unstable_roots_at_length']}")


# --------------------------------------------------------------------------------------------


def print_table() -> bool:
    print("| § | quantity | points | largest abs. difference | largest rel. difference | tolerance | result |")
    print("|---|---|---|---|---|---|---|")
    ok = True
    for r in TABLE:
        tol = f"{r.tolerance:.0e} {'rel.' if r.relative else 'abs.'}" if r.tolerance else "equal"
        discrete = r.tolerance == 0.0
        absd = "–" if discrete else f"{r.max_abs:.2g}"
        reld = "–" if discrete or r.scaled else f"{r.max_rel:.2g}"
        result = "pass" if r.passed or (r.points == 0 and r.quantity.startswith("  of which")) else f"**FAIL** ({len(r.mismatches)})"
        if r.quantity.startswith("  of which"):
            result = "–"
        ok &= result != f"**FAIL** ({len(r.mismatches)})" or r.quantity.startswith("  of which")
        print(f"| {r.section} | {r.quantity} | {r.points} | {absd} | {reld} | {tol} | {result} |")
    for r in TABLE:
        for m in r.mismatches[:10]:
            print(f"MISMATCH [{r.quantity}] {m}", file=sys.stderr)
    return ok


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=SEED)
    parser.add_argument("--json", type=pathlib.Path, help="write the rows (with the mismatches) here")
    parser.add_argument("--only", default="12345", help="sections to run, e.g. 12")
    args = parser.parse_args()
    steps = {
        "1": (audit_closed_forms, 60, audit_hopf, 20, audit_bautin, 10),
        "2": (audit_frequencies, 8, audit_pipe_chart, 10, audit_pipe_boundaries, 10),
        "3": (audit_cycles, 8),
        "4": (audit_impacts, 6, audit_safety_map, 3),
        "5": (audit_convert_and_verdict,),
    }
    for section in "12345":
        spec = steps[section]
        if section not in args.only:
            continue
        if section == "5":
            audit_convert_and_verdict()
            continue
        for k, (fun, n) in enumerate(zip(spec[::2], spec[1::2])):
            try:
                fun(np.random.default_rng([args.seed, int(section), k]), n)
            except Exception as err:  # a crash of one check is a failed row, the others still run
                row(section, f"{fun.__name__} completed", 0.0).agree(False, "", repr(err))
    ok = print_table()
    if args.json:
        args.json.write_text(json.dumps([r.__dict__ | {"passed": r.passed} for r in TABLE], indent=1))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
