"""The CLI's numbers against independent computations from the paper's equations (numpy only).

The reference values come from ``benches/peers/audit/independent.py``, written from the paper
(Eqs 1-39) without reading prv's source: numpy's roots for Eq 15, numpy's eigenvalues of the
hand-differentiated Jacobian, bisection on the Hurwitz determinant for zeta_min, Kuznetsov's
formula for l1 with hand-derived second and third derivatives, the argument principle on the
determinant of the linearised pipe model (Eqs 34-37). The full audit at more points, with the
SciPy simulations, is ``benches/peers/audit/audit.py`` (docs/audit.md).
"""

from __future__ import annotations

import math
import pathlib
import sys
from typing import Any

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]

sys.path.insert(0, str(ROOT / "benches" / "peers" / "audit"))
import independent as ind  # noqa: E402

SEED = 20261218


def points(n: int, key: int):
    rng = np.random.default_rng([SEED, key])
    for _ in range(n):
        yield (
            float(math.exp(rng.uniform(math.log(0.2), math.log(12.0)))),  # q
            float(math.exp(rng.uniform(math.log(0.1), math.log(20.0)))),  # beta
            float(rng.uniform(0.05, 1.5)),  # zeta
            float(rng.uniform(1.0, 10.0)),  # delta
        )


def close(a: float, b: float, rel: float) -> bool:
    return abs(a - b) <= rel * max(abs(a), abs(b))


def test_equilibrium_and_linear_stability_at_random_points(cli: Any) -> None:
    for q, beta, zeta, delta in points(15, 1):
        y1 = ind.equilibrium_lift(q, delta)
        eq = cli("--delta", repr(delta), "equilibrium", "--q", repr(q))
        assert close(eq["y1"], y1, 1e-13) and close(eq["y3"], y1 + delta, 1e-13)
        st = cli("--delta", repr(delta), "stability", "--q", repr(q), "--beta", repr(beta), "--zeta", repr(zeta))
        mine = np.sort_complex(np.linalg.eigvals(ind.jacobian(q, beta, zeta, delta)))
        theirs = np.sort_complex(np.array([complex(e["re"], e["im"]) for e in st["eigenvalues"]]))
        assert np.all(np.abs(mine - theirs) <= 1e-12 * np.maximum(1.0, np.abs(mine)))
        h2 = ind.hurwitz_h2(q, beta, zeta, delta)
        assert abs(st["h2"] - h2) <= 1e-12 * (1.0 + abs(h2))
        zmin = ind.zeta_min(q, beta, delta)
        assert close(st["zeta_min"], zmin, 1e-11)
        assert close(st["omega"], ind.critical_frequency(q, beta, zmin, delta), 1e-11)
        assert st["stable"] == (h2 > 0.0)


def test_stability_flips_across_zeta_min(cli: Any) -> None:
    for q, beta, delta in ((5.0, 0.41, 3.0), (11.0, 3.0, 10.0)):
        zmin = ind.zeta_min(q, beta, delta)
        for factor, stable in ((1 - 1e-7, False), (1 + 1e-7, True)):
            st = cli("--delta", repr(delta), "stability", "--q", repr(q), "--beta", repr(beta),
                     "--zeta", repr(zmin * factor))
            assert st["stable"] is stable


@pytest.mark.parametrize("zeta,beta,delta", [(0.39, 12.0, 3.0), (0.39, 0.41, 3.0), (0.8, 5.0, 8.0), (0.12, 15.0, 1.5)])
def test_hopf_points_and_first_lyapunov_coefficient(cli: Any, zeta: float, beta: float, delta: float) -> None:
    mine = ind.hopf_points(beta, zeta, delta, 0.1, 20.0)
    theirs = sorted(cli("--delta", repr(delta), "hopf", "--zeta", repr(zeta), "--beta", repr(beta)), key=lambda r: r["q"])
    assert len(mine) == len(theirs) >= 1
    for h, t in zip(mine, theirs):
        assert close(t["q"], h.q, 1e-9) and close(t["omega"], h.omega, 1e-9)
        assert close(t["l1"], h.l1, 1e-6)
        assert t["kind"] == ("subcritical" if h.l1 > 0 else "supercritical")
        assert close(t["amplitude_coefficient"], h.amplitude_coefficient, 1e-5)


def test_bautin_point_of_the_paper_s_contour(cli: Any) -> None:
    mine = ind.bautin_points(0.39, 3.0, 0.1, 300.0, n=150)
    theirs = cli("bautin", "--zeta", "0.39")
    assert len(mine) == len(theirs) == 1
    (q, beta, omega), t = mine[0], theirs[0]
    assert close(t["q"], q, 1e-8) and close(t["beta"], beta, 1e-8) and close(t["omega"], omega, 1e-8)


def test_frequencies_of_eq39_are_the_contour_s_hopf_frequencies(cli: Any) -> None:
    for rec in cli("--delta", "4.5", "frequencies", "--zeta", "0.3", "--q", "0.3:11:6"):
        q = rec["q"]
        w1, w2 = ind.eq39_frequencies(q, 0.3, 4.5)
        assert close(rec["omega_1"], w1, 1e-12) and close(rec["omega_2"], w2, 1e-12)
        b1, b2 = ind.contour_betas(q, 0.3, 4.5)
        assert close(rec["omega_1"], ind.critical_frequency(q, b1, 0.3, 4.5), 1e-9)
        assert close(rec["omega_2"], ind.critical_frequency(q, b2, 0.3, 4.5), 1e-9)
        assert close(rec["hopf_lower"]["beta"], b1, 1e-8) and close(rec["hopf_upper"]["beta"], b2, 1e-8)


def test_pipe_root_counts_by_the_argument_principle(cli: Any, tmp_path: pathlib.Path) -> None:
    case = {"q": 7.3, "zeta": 0.21, "phi": 23.0, "delta": 2.2}
    cli("--delta", "2.2", "pipe-chart", "--q", "7.3", "--zeta", "0.21", "--phi", "23.0",
        "--tau", "0.13:0.71:2", "--beta", "0.6:14:2", "--out", str(tmp_path))
    rows = next(tmp_path.glob("pipe_chart_*.csv")).read_text().splitlines()[1:]
    counts = []
    for line in rows:
        tau, beta, count = line.split(",")[:3]
        mine, closeness = ind.pipe_unstable_roots(case["q"], float(beta), case["zeta"], case["delta"], float(tau), case["phi"])
        assert closeness > 1e-3
        assert count == str(mine)
        counts.append(mine)
    assert len(set(counts)) > 1  # the grid straddles a boundary: the check can fail


def test_pipe_boundary_of_eq56_is_a_root_of_the_characteristic_determinant(cli: Any, tmp_path: pathlib.Path) -> None:
    res = cli("pipe-boundaries", "--zeta", "0.39", "--phi", "48.2", "--tau", "0.25", "--q", "3:6:2", "--out", str(tmp_path))
    assert res["points"]
    for p in res["points"]:
        omega = ind.eq39_frequencies(p["q"], 0.39, 3.0)[p["branch"] - 1]
        beta = ind.pipe_critical_beta(p["q"], omega, 0.39, 3.0, 0.25, 48.2)
        assert abs(beta.imag) <= 1e-12 * abs(beta)
        assert close(p["beta"], beta.real, 1e-10)
        assert close(p["beta_from_roots"], beta.real, 1e-8)


def test_conversion_of_the_example_valve(cli: Any) -> None:
    tomllib = pytest.importorskip("tomllib")
    path = ROOT / "examples" / "valve.toml"
    mine = ind.convert(tomllib.loads(path.read_text()))
    theirs = cli("convert", "--config", str(path))
    for key in ("zeta", "delta", "beta", "q", "tau", "phi"):
        assert close(theirs["dimensionless"][key], mine[key], 1e-13)
    for key in ("omega_n_rad_per_s", "z_ref_m", "v_ref_m_per_s", "q_ref_m3_per_s"):
        assert close(theirs["scales"][key], mine[key], 1e-13)
