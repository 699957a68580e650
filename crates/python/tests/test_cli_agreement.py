"""Python and the CLI agree to the last bit: the same inputs give equal JSON (parsed the same
way: Python floats from the CLI's shortest round-trip digits)."""

from __future__ import annotations

import json
import pathlib
from typing import Any

import numpy as np

import prv


def test_equilibrium_is_the_cli_s(cli: Any) -> None:
    for q in (0.3, 5.0, 17.25):
        assert prv.equilibrium(q=q).to_dict() == cli("equilibrium", "--q", repr(q))
    assert prv.equilibrium(q=2.0, delta=5.5).to_dict() == cli("--delta", "5.5", "equilibrium", "--q", "2.0")


def test_stability_is_the_cli_s(cli: Any) -> None:
    for q, beta, zeta in ((5.0, 10.0, 0.2), (1.0, 0.5, 0.39), (12.0, 40.0, 1.5)):
        py = prv.stability(q=q, beta=beta, zeta=zeta)
        ref = cli("stability", "--q", repr(q), "--beta", repr(beta), "--zeta", repr(zeta))
        assert py.to_dict() == ref
        expect = np.array([complex(e["re"], e["im"]) for e in ref["eigenvalues"]])
        assert np.array_equal(py.eigenvalues, expect)


def test_hopf_points_are_the_cli_s(cli: Any) -> None:
    py = prv.hopf_points(zeta=0.39, beta=12.0, q_min=0.5, q_max=15.0)
    ref = cli("hopf", "--zeta", "0.39", "--beta", "12.0", "--q-min", "0.5", "--q-max", "15.0")
    assert len(py) >= 1
    assert [p.to_dict() for p in py] == ref


def test_cycles_are_the_cli_s(cli: Any, tmp_path: pathlib.Path) -> None:
    py = prv.cycles(zeta=0.39, beta=12.0, q_max=8.0, ntst=30, ncol=4)
    ref = cli(
        "cycles", "--zeta", "0.39", "--beta", "12.0", "--q-max", "8.0", "--ntst", "30",
        "--ncol", "4", "--out", str(tmp_path),
    )
    assert py.to_dict() == ref
    assert np.array_equal(py.q, [p["q"] for p in ref["points"]])
    assert py.multipliers.shape == (len(ref["points"]), 3)
    first = ref["points"][0]["multipliers"][0]
    assert py.multipliers[0, 0] == complex(first["re"], first["im"])


def test_a_safety_map_is_the_cli_s(cli: Any, tmp_path: pathlib.Path) -> None:
    summary = cli(
        "safety-map", "--zeta", "0.39", "--q", "1:9:5", "--beta", "0.5:12:4", "--t-run", "300",
        "--out", str(tmp_path),
    )
    ref = json.loads(pathlib.Path(summary["files"][1]).read_text())
    # the CLI's axes, as it computed them, are the Python call's arrays
    q = [g["q"] for g in ref["grid"][:5]]
    beta = [g["beta"] for g in ref["grid"][::5]]
    py = prv.safety_map(zeta=0.39, q=np.array(q), beta=np.array(beta), t_run=300.0)
    ref.pop("files")
    assert py.to_dict() == ref
    assert py.codes.shape == (4, 5)
    names = [prv.CLASS_NAMES[int(c)] for c in py.codes.ravel()]
    assert names == [g["class"] or "failed" for g in ref["grid"]]
    assert py.summary == summary["summary"]


def test_a_simulation_is_the_cli_s(cli: Any, tmp_path: pathlib.Path) -> None:
    ref = cli(
        "simulate", "--q", "5.0", "--beta", "10.0", "--zeta", "0.1", "--t-end", "200",
        "--samples", "500", "--out", str(tmp_path),
    )
    py = prv.simulate(q=5.0, beta=10.0, zeta=0.1, t_end=200.0, samples=500)
    files = ref.pop("files")
    assert py.to_dict() == ref
    assert py.steady_class == ref["class"]
    # the samples are the CLI's CSV (printed there with 9 and 12 digits)
    csv = np.loadtxt(files[0], delimiter=",", skiprows=1)
    assert py.t.shape == (500,) and py.y.shape == (500, 3)
    assert np.allclose(py.t, csv[:, 0], rtol=1e-8, atol=0)
    assert np.allclose(py.y, csv[:, 1:4], rtol=1e-11, atol=1e-300)


def test_the_valve_conversion_is_the_cli_s(cli: Any) -> None:
    assert prv.PhysicalValve.example().to_dict() == cli("convert")
    path = pathlib.Path(__file__).resolve().parents[3] / "examples" / "valve.toml"
    assert prv.PhysicalValve.from_toml(path).to_dict() == cli("convert", "--config", str(path))


def test_bistable_ranges_are_the_cli_s(cli: Any) -> None:
    py = prv.bistability(zeta=0.39, beta=12.0)
    ref = cli("bistability", "--zeta", "0.39", "--beta", "12.0")
    assert py.to_dict() == ref
    assert py.ranges == [(r["q_min"], r["q_max"]) for r in ref["ranges"]]
    assert len(py.ranges) >= 1  # Fig 6a: the subcritical Hopf point's bistable range


def test_pipe_hopf_points_are_the_cli_s(cli: Any) -> None:
    py = prv.pipe_hopf(q=3.0, tau=0.25, zeta=0.39, phi=48.2)
    ref = cli("pipe-hopf", "--q", "3.0", "--tau", "0.25", "--zeta", "0.39", "--phi", "48.2")
    assert len(py) >= 1
    assert [p.to_dict() for p in py] == ref


def test_the_verdict_is_the_cli_s(cli: Any) -> None:
    path = pathlib.Path(__file__).resolve().parents[3] / "examples" / "valve.toml"
    # the defaults of prv verdict, and a shorter run
    assert prv.verdict().to_dict() == cli("verdict")
    py = prv.verdict(t_run=300.0)
    assert py.to_dict() == cli("verdict", "--t-run", "300.0")
    assert py.alone_reasons == cli("verdict", "--t-run", "300.0")["reasons"]
    valve = prv.PhysicalValve.from_toml(path)
    ref = cli("verdict", "--config", str(path), "--t-run", "300.0", "--dq", "0.25")
    py = prv.verdict(valve, t_run=300.0, dq=0.25)
    assert py.to_dict() == ref
    assert py.sentence == ref["assessment"]["sentence"] and py.safe == ref["assessment"]["safe"]
    assert py.zeta == valve.dimensionless()["zeta"]


def test_the_frequencies_are_the_cli_s(cli: Any) -> None:
    py = prv.frequencies(zeta=0.39)
    ref = cli("frequencies", "--zeta", "0.39")
    assert py.to_dict()["rows"] == ref
    assert np.array_equal(py.q, [r["q"] for r in ref])
    py = prv.frequencies(zeta=0.2, q_min=1.0, q_max=10.0, points=7, delta=5.5)
    ref = cli("--delta", "5.5", "frequencies", "--zeta", "0.2", "--q", "1.0:10.0:7")
    assert py.to_dict()["rows"] == ref
    # the Hopf frequencies on the contour agree with Eq 39 (the check the command reports)
    assert py.largest_difference() is not None and py.largest_difference() < 1e-9
