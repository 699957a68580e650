"""The Bautin points, the impacting orbits and the pipe's cycle branch: equal to the CLI's JSON
to the last bit for the same inputs, with numpy views of that JSON, and bad input named."""

from __future__ import annotations

import inspect
import json
import pathlib
import pickle
from typing import Any

import numpy as np
import pytest

import prv

# the CLI tests' plastic-seat run: a short one with a seated family
PLASTIC = dict(zeta=0.39, beta=12.0, restitution=0.0, max_events=2, q_start=0.5, q_min=0.3, q_max=0.7, doublings=0)
PLASTIC_ARGS = [
    "--zeta", "0.39", "--beta", "12.0", "--restitution", "0.0", "--max-events", "2",
    "--q-start", "0.5", "--q-min", "0.3", "--q-max", "0.7", "--doublings", "0",
]


def test_bautin_points_are_the_cli_s(cli: Any) -> None:
    py = prv.bautin_points(zeta=0.39)
    ref = cli("bautin", "--zeta", "0.39")
    assert len(py) >= 1
    assert [p.to_dict() for p in py] == ref
    assert py[0].q == ref[0]["q"] and py[0].beta == ref[0]["beta"]


def test_a_bautin_point_lies_on_the_zeta_contour() -> None:
    # independent of the continuation: at a Bautin point ζ_min(q, β) of Eq 20 is the contour's ζ
    for p in prv.bautin_points(zeta=0.39):
        s = prv.stability(q=p.q, beta=p.beta, zeta=0.39)
        assert s.zeta_min == pytest.approx(0.39, rel=1e-6)


def test_impact_cycles_are_the_cli_s(cli: Any) -> None:
    py = prv.impact_cycles(**PLASTIC)  # type: ignore[arg-type]
    ref = cli("impact-cycles", *PLASTIC_ARGS)
    assert py.to_dict() == ref
    assert len(py.families) == len(ref["families"]) >= 1
    family = py.families[0]
    assert np.array_equal(family.q, [p["q"] for p in ref["families"][0]["points"]])
    assert np.array_equal(family.stable, [p["stable"] for p in ref["families"][0]["points"]])
    assert family.multiplier_moduli.shape[0] == len(family.q)
    assert pickle.loads(pickle.dumps(py)) == py


def test_pipe_cycles_are_the_cli_s(cli: Any, tmp_path: pathlib.Path) -> None:
    py = prv.pipe_cycles(q=10.0, tau=0.25, zeta=0.39, phi=48.2, max_steps=40)
    ref = cli(
        "pipe-cycles", "--q", "10.0", "--tau", "0.25", "--zeta", "0.39", "--phi", "48.2",
        "--max-steps", "40", "--out", str(tmp_path),
    )
    assert py.to_dict() == ref
    assert np.array_equal(py.beta, [p["beta"] for p in ref["points"]])
    first = ref["points"][0]["multipliers"][0]
    assert py.multipliers[0, 0] == complex(first["re"], first["im"])
    # the trivial multiplier's accuracy check, independent of the branch's own report
    assert np.all(py.trivial_multiplier_error <= py.diagnostics["max_trivial_multiplier_error"])
    assert pickle.loads(pickle.dumps(py)) == py


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: prv.bautin_points(zeta=-0.1), "zeta"),
        (lambda: prv.bautin_points(zeta=0.39, q_window=(5.0, 1.0)), "q_window"),
        (lambda: prv.bautin_points(zeta=0.39, beta_window=(0.0, 1.0)), "beta_window"),
        (lambda: prv.impact_cycles(zeta=0.39, beta=-1.0), "beta"),
        (lambda: prv.impact_cycles(zeta=0.39, beta=12.0, beta_start=0.0), "beta_start"),
        (lambda: prv.impact_cycles(zeta=0.39, beta=12.0, restitution=1.5), "restitution"),
        (lambda: prv.impact_cycles(zeta=0.39, beta=12.0, max_events=0), "max_events"),
        (lambda: prv.impact_cycles(zeta=0.39, beta=12.0, doublings=-1), "doublings"),
        (lambda: prv.pipe_cycles(q=10.0, tau=0.25, zeta=0.39, phi=48.2, stiffness=-5.0), "stiffness"),
        (lambda: prv.pipe_cycles(q=10.0, tau=0.25, zeta=0.39, phi=48.2, ntst=0), "ntst"),
    ],
)
def test_bad_input_names_the_argument(call: Any, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        call()


def test_the_defaults_are_the_library_s() -> None:
    defaults = json.loads(prv._prv.defaults_json())
    sig = inspect.signature(prv.impact_cycles).parameters
    for key in ("q_start", "q_min", "q_max", "max_events", "restitution", "stick_velocity"):
        assert sig[key].default == defaults["impact_cycles"][key]
    sig = inspect.signature(prv.pipe_cycles).parameters
    for key in ("beta_min", "beta_max", "ntst", "ncol", "max_steps"):
        assert sig[key].default == defaults["pipe_cycles"][key]
