"""Independent re-derivations of prv's closed forms from the paper's equations, numpy only.

Kadar & Stepan, *Nonlinear dynamics and safety aspects of pressure relief valves*. Nothing here
is read from prv's source: every quantity is built from the printed equations by a route of its
own (a polynomial root finder for Eq 15, a numerical eigen-solver of the Jacobian of Eqs 11-13,
bisection on the Hurwitz determinant instead of the closed form of Eq 20, Kuznetsov's invariant
formula for l1 with hand-derived derivatives, the argument principle on the determinant of the
linearised Eqs 34-37 for the pipe model). Used by ``audit.py`` (with SciPy for the simulations)
and by the numpy-only pytest ``crates/python/tests/test_independent_audit.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

# --------------------------------------------------------------------------------------------
# Eq 15: the equilibrium, and the linearisation of Eqs 11-13
# --------------------------------------------------------------------------------------------


def equilibrium_lift(q: float, delta: float) -> float:
    """The positive root y1 of y1^3 + delta y1^2 - q^2 = 0 (Eq 15): numpy's companion-matrix
    roots, then two Newton steps on the cubic for the last digits."""
    roots = np.roots([1.0, delta, 0.0, -q * q])
    real = [r.real for r in roots if abs(r.imag) < 1e-9 * (1.0 + abs(r)) and r.real > 0.0]
    y1 = max(real)
    for _ in range(3):
        value = y1 ** 3 + delta * y1 ** 2 - q * q
        slope = 3.0 * y1 ** 2 + 2.0 * delta * y1
        y1 -= value / slope
    return y1


def jacobian(q: float, beta: float, zeta: float, delta: float) -> np.ndarray:
    """The Jacobian of Eqs 11-13 at the equilibrium, differentiated by hand (f3 = beta (q - y1
    sqrt(y3)): df3/dy1 = -beta sqrt(y3), df3/dy3 = -beta y1 / (2 sqrt(y3)))."""
    y1 = equilibrium_lift(q, delta)
    s = math.sqrt(y1 + delta)
    return np.array(
        [[0.0, 1.0, 0.0], [-1.0, -2.0 * zeta, 1.0], [-beta * s, 0.0, -beta * y1 / (2.0 * s)]]
    )


def characteristic_coefficients(q: float, beta: float, zeta: float, delta: float) -> Tuple[float, float, float]:
    """(a2, a1, a0) of det(lambda I - J) = lambda^3 + a2 lambda^2 + a1 lambda + a0, from the
    trace, the sum of principal 2x2 minors and the determinant of J (not from Eq 18's print)."""
    j = jacobian(q, beta, zeta, delta)
    a2 = -np.trace(j)
    minors = (
        j[0, 0] * j[1, 1] - j[0, 1] * j[1, 0]
        + j[0, 0] * j[2, 2] - j[0, 2] * j[2, 0]
        + j[1, 1] * j[2, 2] - j[1, 2] * j[2, 1]
    )
    a0 = -np.linalg.det(j)
    return float(a2), float(minors), float(a0)


def hurwitz_h2(q: float, beta: float, zeta: float, delta: float) -> float:
    """The second Hurwitz determinant a2 a1 - a0 of the cubic (Eq 19)."""
    a2, a1, a0 = characteristic_coefficients(q, beta, zeta, delta)
    return a2 * a1 - a0


def bisect(fun, lo: float, hi: float, tol: float = 1e-15, iterations: int = 200) -> float:
    """A root of fun in [lo, hi] (fun(lo), fun(hi) of opposite signs) by bisection."""
    flo = fun(lo)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        fmid = fun(mid)
        if fmid == 0.0:
            return mid
        if (fmid < 0.0) == (flo < 0.0):
            lo, flo = mid, fmid
        else:
            hi = mid
        if hi - lo <= tol * max(1.0, abs(mid)):
            break
    return 0.5 * (lo + hi)


def zeta_min(q: float, beta: float, delta: float) -> float:
    """The damping ratio where H2 changes sign (Eq 20's zeta_min), by bisection on H2(zeta):
    H2 is -beta sqrt(y3) < 0 at zeta = 0 and grows without bound."""
    hi = 1.0
    while hurwitz_h2(q, beta, hi, delta) <= 0.0:
        hi *= 2.0
    return bisect(lambda z: hurwitz_h2(q, beta, z, delta), 0.0, hi)


def critical_frequency(q: float, beta: float, zeta: float, delta: float) -> float:
    """At a Hopf point lambda = +-i omega solves the cubic, so omega^2 = a1 (with a0 = a2 a1)."""
    return math.sqrt(characteristic_coefficients(q, beta, zeta, delta)[1])


# --------------------------------------------------------------------------------------------
# Hopf points in q and Kuznetsov's first Lyapunov coefficient
# --------------------------------------------------------------------------------------------


def hopf_flow_rates(beta: float, zeta: float, delta: float, q_min: float, q_max: float, n: int = 4000) -> List[float]:
    """The q in [q_min, q_max] where H2(q) = 0 at fixed (beta, zeta): sign changes on a
    logarithmic grid of n points, each refined by bisection."""
    grid = np.geomspace(q_min, q_max, n)
    values = [hurwitz_h2(q, beta, zeta, delta) for q in grid]
    found = []
    for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
        if (fa < 0.0) != (fb < 0.0):
            found.append(bisect(lambda q: hurwitz_h2(q, beta, zeta, delta), a, b))
    return found


def _second_derivative(x: np.ndarray, y: np.ndarray, beta: float, y1: float, y3: float) -> np.ndarray:
    """B(x, y) of Eqs 11-13 at the equilibrium: only f3 = -beta y1 sqrt(y3) is nonlinear, with
    f3_13 = -beta / (2 sqrt(y3)), f3_33 = beta y1 / (4 y3^(3/2)), f3_11 = 0 (cf. Eq 45)."""
    d13 = -beta / (2.0 * math.sqrt(y3))
    d33 = beta * y1 / (4.0 * y3 ** 1.5)
    out = np.zeros(3, dtype=complex)
    out[2] = d13 * (x[0] * y[2] + x[2] * y[0]) + d33 * x[2] * y[2]
    return out


def _third_derivative(x: np.ndarray, y: np.ndarray, z: np.ndarray, beta: float, y1: float, y3: float) -> np.ndarray:
    """C(x, y, z): f3_133 = beta / (4 y3^(3/2)) (three index orders), f3_333 = -3 beta y1 /
    (8 y3^(5/2))."""
    d133 = beta / (4.0 * y3 ** 1.5)
    d333 = -3.0 * beta * y1 / (8.0 * y3 ** 2.5)
    out = np.zeros(3, dtype=complex)
    out[2] = d133 * (x[0] * y[2] * z[2] + x[2] * y[0] * z[2] + x[2] * y[2] * z[0]) + d333 * x[2] * y[2] * z[2]
    return out


@dataclass
class HopfPoint:
    q: float
    omega: float
    l1: float
    real_part_speed: float  # d Re(lambda) / dq at q_cr

    @property
    def amplitude_coefficient(self) -> float:
        """kappa of r = kappa sqrt|q - q_cr| in the normal form ż = (mu + i omega) z + c1 z |z|^2
        with mu = Re(lambda)'(q - q_cr) and Kuznetsov's l1 = Re(c1) / omega: r^2 = -mu / Re(c1),
        kappa = sqrt|Re(lambda)' / (omega l1)| (Eq 21)."""
        return math.sqrt(abs(self.real_part_speed / (self.omega * self.l1)))


def first_lyapunov(q: float, beta: float, zeta: float, delta: float) -> Tuple[float, float]:
    """(omega, l1) at a Hopf point by Kuznetsov's formula (Elements of Applied Bifurcation Theory,
    Eq 3.20): l1 = Re(<p, C(v, v, v̄)> - 2 <p, B(v, A^-1 B(v, v̄))> + <p, B(v̄, (2 i omega - A)^-1
    B(v, v))>) / (2 omega), with A v = i omega v, |v| = 1, A^T p = -i omega p, <p, v> = 1."""
    a = jacobian(q, beta, zeta, delta)
    y1 = equilibrium_lift(q, delta)
    y3 = y1 + delta
    values, vectors = np.linalg.eig(a)
    k = int(np.argmax(values.imag))
    omega = float(values[k].imag)
    v = vectors[:, k] / np.linalg.norm(vectors[:, k])
    lvalues, lvectors = np.linalg.eig(a.T)
    p = lvectors[:, int(np.argmin(np.abs(lvalues - (-1j * omega))))]
    p = p / np.conj(np.vdot(p, v))  # <p, v> = conj(p) . v = 1
    b_vv = _second_derivative(v, v, beta, y1, y3)
    b_vvbar = _second_derivative(v, np.conj(v), beta, y1, y3)
    h11 = np.linalg.solve(a, b_vvbar)
    h20 = np.linalg.solve(2j * omega * np.eye(3) - a, b_vv)
    total = (
        np.vdot(p, _third_derivative(v, v, np.conj(v), beta, y1, y3))
        - 2.0 * np.vdot(p, _second_derivative(v, h11, beta, y1, y3))
        + np.vdot(p, _second_derivative(np.conj(v), h20, beta, y1, y3))
    )
    return omega, float(total.real / (2.0 * omega))


def leading_real_part(q: float, beta: float, zeta: float, delta: float) -> float:
    """The largest real part of the Jacobian's eigenvalues (numpy)."""
    return float(np.max(np.linalg.eigvals(jacobian(q, beta, zeta, delta)).real))


def hopf_points(beta: float, zeta: float, delta: float, q_min: float, q_max: float) -> List[HopfPoint]:
    """Every Hopf point in q with omega, l1 and d Re(lambda)/dq (central difference of numpy's
    eigenvalues, step 1e-6 q)."""
    out = []
    for q in hopf_flow_rates(beta, zeta, delta, q_min, q_max):
        omega, l1 = first_lyapunov(q, beta, zeta, delta)
        h = 1e-6 * q
        speed = (leading_real_part(q + h, beta, zeta, delta) - leading_real_part(q - h, beta, zeta, delta)) / (2 * h)
        out.append(HopfPoint(q, omega, l1, speed))
    return out


# --------------------------------------------------------------------------------------------
# The contour zeta_min(q, beta) = zeta, Bautin points, Eq 39
# --------------------------------------------------------------------------------------------


def contour_betas(q: float, zeta: float, delta: float) -> List[float]:
    """The beta > 0 with H2(q, beta, zeta) = 0. H2 is a quadratic in beta (its coefficients read
    off three evaluations of H2, not from Eq 19's print); numpy's roots."""
    h0 = hurwitz_h2(q, 0.0, zeta, delta)
    h1 = hurwitz_h2(q, 1.0, zeta, delta)
    h2v = hurwitz_h2(q, 2.0, zeta, delta)
    # H2(beta) = c2 beta^2 + c1 beta + c0 from the values at 0, 1, 2
    c0 = h0
    c2 = (h2v - 2.0 * h1 + h0) / 2.0
    c1 = h1 - c0 - c2
    roots = np.roots([c2, c1, c0])
    betas = sorted(float(r.real) for r in roots if abs(r.imag) < 1e-12 * abs(r) and r.real > 0.0)
    # polish each on H2 itself by secant steps
    polished = []
    for b in betas:
        x0, x1 = b, b * (1.0 + 1e-7)
        f0, f1 = hurwitz_h2(q, x0, zeta, delta), hurwitz_h2(q, x1, zeta, delta)
        for _ in range(4):
            if f1 == f0:
                break
            x0, x1, f0 = x1, x1 - f1 * (x1 - x0) / (f1 - f0), f1
            f1 = hurwitz_h2(q, x1, zeta, delta)
        polished.append(x1)
    return polished


def eq39_frequencies(q: float, zeta: float, delta: float) -> Optional[Tuple[float, float]]:
    """omega_1 < omega_2 of Eq 39 as printed, at the lift of Eq 15; None when not real."""
    y1 = equilibrium_lift(q, delta)
    a = 2.0 - 2.0 * zeta ** 2 + delta / y1
    disc = a * a - (2.0 * delta / y1 + 3.0)
    if disc < 0.0 or a - math.sqrt(disc) < 0.0:
        return None
    return math.sqrt(a - math.sqrt(disc)), math.sqrt(a + math.sqrt(disc))


def bautin_points(zeta: float, delta: float, q_min: float, q_max: float, n: int = 600) -> List[Tuple[float, float, float]]:
    """(q, beta, omega) where l1 changes sign along each branch beta_i(q) of the contour
    zeta_min = zeta (q on a logarithmic grid, sign changes refined by bisection in q)."""
    grid = np.geomspace(q_min, q_max, n)
    found = []
    for branch in (0, 1):
        def l1_at(q: float) -> Optional[float]:
            betas = contour_betas(q, zeta, delta)
            if len(betas) != 2:
                return None
            return first_lyapunov(q, betas[branch], zeta, delta)[1]

        values = [l1_at(q) for q in grid]
        for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
            if fa is None or fb is None or (fa < 0.0) == (fb < 0.0):
                continue
            q = bisect(lambda x: l1_at(x), a, b, tol=1e-13)
            beta = contour_betas(q, zeta, delta)[branch]
            found.append((q, beta, critical_frequency(q, beta, zeta, delta)))
    return found


# --------------------------------------------------------------------------------------------
# The pipe model (Eqs 34-37): its characteristic function and unstable-root count
# --------------------------------------------------------------------------------------------


def pipe_matrix(lam: np.ndarray, q: float, beta: float, zeta: float, delta: float, tau: float, phi: float) -> np.ndarray:
    """The characteristic matrix M(lambda) of Eqs 34-37 linearised at the equilibrium (y1* of
    Eq 15, y3* = y1* + delta, f* = phi q / 2), for perturbations (eta1, eta2, eta3, g) e^(lambda T)
    with E = e^(-lambda tau): rows
    [lambda, -1, 0, 0], [1, lambda + 2 zeta, -1, 1 - E], [0, 0, lambda, beta (1 + E) / phi],
    [-phi s, 0, -phi k, 1 + E + phi k (1 - E)] with s = sqrt(y3*), k = y1* / (2 s)."""
    y1 = equilibrium_lift(q, delta)
    s = math.sqrt(y1 + delta)
    k = y1 / (2.0 * s)
    lam = np.asarray(lam, dtype=complex)
    e = np.exp(-lam * tau)
    m = np.zeros(lam.shape + (4, 4), dtype=complex)
    m[..., 0, 0] = lam
    m[..., 0, 1] = -1.0
    m[..., 1, 0] = 1.0
    m[..., 1, 1] = lam + 2.0 * zeta
    m[..., 1, 2] = -1.0
    m[..., 1, 3] = 1.0 - e
    m[..., 2, 2] = lam
    m[..., 2, 3] = beta * (1.0 + e) / phi
    m[..., 3, 0] = -phi * s
    m[..., 3, 2] = -phi * k
    m[..., 3, 3] = 1.0 + e + phi * k * (1.0 - e)
    return m


def pipe_normalised(lam: np.ndarray, q: float, beta: float, zeta: float, delta: float, tau: float, phi: float) -> np.ndarray:
    """F(lambda) = det M(lambda) / ((lambda + 1)^3 D(lambda)), D = 1 + phi k + E (1 - phi k) the
    neutral part (no zero for Re lambda >= 0, since |1 - phi k| < 1 + phi k): F -> 1 uniformly as
    |lambda| -> infinity in the closed right half-plane, and has the zeros of det M there."""
    y1 = equilibrium_lift(q, delta)
    k = y1 / (2.0 * math.sqrt(y1 + delta))
    lam = np.asarray(lam, dtype=complex)
    e = np.exp(-lam * tau)
    neutral = 1.0 + phi * k + e * (1.0 - phi * k)
    return np.linalg.det(pipe_matrix(lam, q, beta, zeta, delta, tau, phi)) / ((lam + 1.0) ** 3 * neutral)


def pipe_unstable_roots(q: float, beta: float, zeta: float, delta: float, tau: float, phi: float) -> Tuple[int, float]:
    """(count, closeness): the number of zeros of det M in Re lambda > 0 by the argument
    principle, N = -(1/pi) [arg F(i omega)]_{omega = 0}^{infinity} (F(-i omega) = conj F(i omega)),
    on an omega grid fine against both the delay's period 2 pi / tau and the valve's unit scale,
    refined where the phase moves by more than 0.2; closeness = min |F(i omega)| on the grid (a
    root near the axis makes the count fragile)."""
    top = 4000.0
    step = min(2e-3, 2e-2 * tau)
    omega = np.concatenate([np.arange(0.0, 50.0, step), np.arange(50.0, top, min(0.05, 0.1 * tau))])
    values = pipe_normalised(1j * omega, q, beta, zeta, delta, tau, phi)
    for _ in range(12):
        jumps = np.abs(np.angle(values[1:] / values[:-1]))
        bad = np.nonzero(jumps > 0.2)[0]
        if bad.size == 0:
            break
        mids = 0.5 * (omega[bad] + omega[bad + 1])
        omega = np.sort(np.concatenate([omega, mids]))
        values = pipe_normalised(1j * omega, q, beta, zeta, delta, tau, phi)
    phase = np.unwrap(np.angle(values))
    tail = abs(values[-1] - 1.0)
    if tail > 0.2:
        raise ValueError(f"F(i omega) has not approached 1 at omega = {top} (|F - 1| = {tail})")
    total = phase[-1] - phase[0] - np.angle(values[-1])  # arg F(i infinity) = 0
    count = -total / math.pi
    return int(round(count)), float(np.min(np.abs(values)))


def pipe_critical_beta(q: float, omega: float, zeta: float, delta: float, tau: float, phi: float) -> complex:
    """det M(i omega) is affine in beta (beta enters only row 3): the beta with det M = 0 is
    -det M(beta = 0) / (det M(beta = 1) - det M(beta = 0)); real at a true crossing frequency."""
    lam = np.array([1j * omega])
    d0 = np.linalg.det(pipe_matrix(lam, q, 0.0, zeta, delta, tau, phi))[0]
    d1 = np.linalg.det(pipe_matrix(lam, q, 1.0, zeta, delta, tau, phi))[0]
    if d1 == d0:  # beta does not enter det M here: no finite crossing
        return complex(math.inf, 0.0)
    return complex(-d0 / (d1 - d0))


# --------------------------------------------------------------------------------------------
# Physical valve -> dimensionless parameters (Eqs 1, 2, 9, 10, 14, 38; tau = 2 l omega_n / a)
# --------------------------------------------------------------------------------------------


def convert(valve: dict) -> dict:
    """The dimensionless groups and reference scales of a valve in SI units (the keys of
    examples/valve.toml), straight from the paper's definitions."""
    m, k, c = valve["mass"], valve["stiffness"], valve["damping"]
    p0 = valve.get("ambient_pressure", 1.0e5)
    area, diameter, cd = valve["disc_area"], valve["seat_diameter"], valve["discharge_coefficient"]
    rho, bulk, volume, q_in = valve["density"], valve["bulk_modulus"], valve["vessel_volume"], valve["inlet_flow"]
    omega_n = math.sqrt(k / m)  # Eq 1
    zeta = c / (2.0 * m * omega_n)  # Eq 1
    z_ref = area * p0 / k  # Eq 9
    q_ref = cd * diameter * math.pi * z_ref * math.sqrt(2.0 * p0 / rho)  # Eq 10
    delta = valve["set_pressure"] / p0  # Eq 14 (= z0 / z_ref by Eq 2)
    out = {
        "zeta": zeta,
        "delta": delta,
        "beta": bulk / volume * q_ref / (omega_n * p0),  # Eq 14
        "q": q_in / q_ref,  # Eq 14
        "omega_n_rad_per_s": omega_n,
        "natural_frequency_hz": omega_n / (2.0 * math.pi),
        "z_ref_m": z_ref,
        "v_ref_m_per_s": omega_n * z_ref,
        "p_ref_pa": p0,
        "q_ref_m3_per_s": q_ref,
        "precompression_m": valve["set_pressure"] * area / k,  # Eq 2
    }
    pipe = valve.get("pipe")
    if pipe:
        out["tau"] = 2.0 * pipe["length"] * omega_n / pipe["sound_speed"]
        out["phi"] = rho * pipe["sound_speed"] * q_ref / (pipe["area"] * p0)  # Eq 38
    return out
