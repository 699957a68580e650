"""The sweep: equal to the CLI's JSON to the last bit, its settled equilibria on the closed form
of Eq 15 and its Hopf point that of the continuation, bad input named."""

from __future__ import annotations

import pathlib
import pickle
from typing import Any

import numpy as np
import pytest

import prv

ARGS = dict(zeta=0.39, beta=12.0, q_min=0.5, q_max=6.5, dq=1.0, t_run=300.0)


def test_the_sweep_is_the_cli_s(cli: Any, tmp_path: pathlib.Path) -> None:
    py = prv.sweep(**ARGS)  # type: ignore[arg-type]
    ref = cli(
        "sweep", "--zeta", "0.39", "--beta", "12.0", "--q-min", "0.5", "--q-max", "6.5",
        "--dq", "1.0", "--t-run", "300.0", "--out", str(tmp_path),
    )
    for key in ("files", "cycle_branch"):
        ref.pop(key)
    assert py.to_dict() == ref
    assert np.array_equal(py.q, [p["q"] for p in ref["up"]])
    assert np.array_equal(py.q, [p["q"] for p in ref["down"]])
    assert py.down_class == [p["class"] for p in ref["down"]]
    assert py.up_class == [p["class"] for p in ref["up"]]
    assert pickle.loads(pickle.dumps(py)) == py


def test_settled_equilibria_and_the_hopf_point_agree_with_independent_answers() -> None:
    py = prv.sweep(**ARGS)  # type: ignore[arg-type]
    settled = [i for i, c in enumerate(py.up_class) if c == "equilibrium"]
    assert settled, py.up_class
    for i in settled:
        # the simulation settles on the closed-form equilibrium of Eq 15
        assert py.up_y1_max[i] == pytest.approx(prv.equilibrium(q=float(py.q[i])).y1, rel=1e-4)
    continued = prv.hopf_points(zeta=0.39, beta=12.0, q_min=0.5, q_max=6.5)
    assert [h["q"] for h in py.hopf] == pytest.approx([h.q for h in continued], rel=1e-6)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(ARGS, zeta=-0.1), "zeta"),
        (dict(ARGS, beta=0.0), "beta"),
        (dict(ARGS, dq=-1.0), "dq"),
        (dict(ARGS, t_run=0.0), "t_run"),
        (dict(ARGS, q_max=0.1), "q_max"),
    ],
)
def test_bad_input_names_the_argument(kwargs: Any, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        prv.sweep(**kwargs)
