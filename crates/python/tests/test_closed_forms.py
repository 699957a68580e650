"""Closed-form checks, independent of the CLI: the equilibrium solves the model's equations
(Eqs 11–13 at rest, Eq 15) and ζ_min lies on the stability boundary (Eq 20): at ζ = ζ_min the
Hurwitz determinant H2 vanishes and a pair of eigenvalues is ±iω."""

from __future__ import annotations

import math

import numpy as np
import pytest

import prv


@pytest.mark.parametrize("q,delta", [(0.5, 3.0), (5.0, 3.0), (12.0, 3.0), (2.0, 6.0)])
def test_the_equilibrium_solves_the_rest_equations(q: float, delta: float) -> None:
    e = prv.equilibrium(q=q, delta=delta)
    # Eq 12 at rest: y1 + δ = y3 (spring force balances the pressure force); Eq 13 at rest:
    # q = y1 √y3 (inflow equals the outflow through the opening)
    assert e.y2 == 0.0
    assert e.y3 == pytest.approx(e.y1 + delta, rel=1e-13)
    assert e.y1 * math.sqrt(e.y3) == pytest.approx(q, rel=1e-12)


@pytest.mark.parametrize("q,beta", [(1.0, 1.0), (5.0, 10.0), (8.0, 0.3), (3.0, 50.0)])
def test_zeta_min_is_on_the_eq_20_boundary(q: float, beta: float) -> None:
    zmin = prv.stability(q=q, beta=beta, zeta=0.1).zeta_min
    if zmin <= 0:
        pytest.skip("no damping needed at this point")
    at = prv.stability(q=q, beta=beta, zeta=zmin)
    above = prv.stability(q=q, beta=beta, zeta=zmin * 1.01)
    below = prv.stability(q=q, beta=beta, zeta=zmin * 0.99)
    assert above.stable and not below.stable
    assert abs(at.h2) < 1e-9 * max(1.0, abs(below.h2))
    crossing = at.eigenvalues[np.argmin(np.abs(at.eigenvalues.real))]
    assert abs(crossing.real) < 1e-7
    assert abs(abs(crossing.imag) - at.omega) < 1e-7 * at.omega


def test_the_eigenvalues_are_the_roots_of_a_real_cubic() -> None:
    s = prv.stability(q=5.0, beta=10.0, zeta=0.2)
    assert s.eigenvalues.dtype == np.complex128 and s.eigenvalues.shape == (3,)
    coefficients = np.poly(s.eigenvalues)
    assert np.max(np.abs(coefficients.imag)) < 1e-9 * np.max(np.abs(coefficients))
    # stable iff every root is in the left half plane
    assert s.stable == bool(np.all(s.eigenvalues.real < 0))


def test_a_valve_point_from_a_physical_valve_is_its_dimensionless_point() -> None:
    v = prv.PhysicalValve.example()
    d = v.dimensionless()
    p = v.valve_point()
    assert (p.zeta, p.delta, p.beta, p.q) == (d["zeta"], d["delta"], d["beta"], d["q"])
    s = v.scales()
    assert s["natural_frequency_hz"] == pytest.approx(s["omega_n_rad_per_s"] / (2 * math.pi), rel=1e-14)
