"""A good Python library: ValueError naming the argument, picklable results, the CLI's defaults,
the optional progress bar."""

from __future__ import annotations

import inspect
import json
import pathlib
import pickle
from typing import Any, Callable, Dict

import numpy as np
import pytest

import prv
from prv import _prv

# the fields of examples/valve.toml
FIELDS: Dict[str, Any] = dict(
    mass=0.1, stiffness=1.0e4, damping=24.7, set_pressure=3.0e5, disc_area=3.14159e-4,
    seat_diameter=0.02, discharge_coefficient=0.6, density=1000.0, bulk_modulus=1.5e9,
    vessel_volume=0.1, inlet_flow=8.4e-3, ambient_pressure=1.0e5, restitution=0.9,
    pipe={"length": 0.5, "sound_speed": 1200.0, "area": 4.15e-4},
)
EXAMPLE = pathlib.Path(__file__).resolve().parents[3] / "examples" / "valve.toml"


@pytest.mark.parametrize(
    "call,name",
    [
        (lambda: prv.equilibrium(q=-1.0), "q"),
        (lambda: prv.equilibrium(q=1.0, delta=0.0), "delta"),
        (lambda: prv.stability(q=1.0, beta=float("nan"), zeta=0.1), "beta"),
        (lambda: prv.stability(q=1.0, beta=1.0, zeta=-0.1), "zeta"),
        (lambda: prv.ValvePoint(zeta=0.1, beta=-2.0), "beta"),
        (lambda: prv.hopf_points(zeta=0.39, beta=12.0, q_min=5.0, q_max=1.0), "q_max"),
        (lambda: prv.hopf_points(zeta=0.39, beta=12.0, q_min=-5.0), "q_min"),
        (lambda: prv.cycles(zeta=0.39, beta=12.0, q_min=3.0, q_max=2.0), "q_min"),
        (lambda: prv.safety_map(zeta=0.39, q=[1.0, -1.0], beta=[1.0]), "q"),
        (lambda: prv.safety_map(zeta=0.39, q=[1.0], beta=[]), "beta"),
        (lambda: prv.safety_map(zeta=0.39, q=[[1.0]], beta=[1.0]), "q"),
        (lambda: prv.safety_map(zeta=0.39, q=[1.0], beta=[1.0], t_run=0.0), "t_run"),
        (lambda: prv.safety_map(zeta=0.39, q=[1.0], beta=[1.0], threads=0), "threads"),
        (lambda: prv.simulate(q=1.0, beta=1.0, zeta=0.1, start="closed"), "start"),
        (lambda: prv.simulate(q=1.0, beta=1.0, zeta=0.1, t_end=-1.0), "t_end"),
        (lambda: prv.PhysicalValve(**{**FIELDS, "mass": -1.0}), "mass"),
        (lambda: prv.PhysicalValve(**{**FIELDS, "pipe": {"length": 0.5}}), "sound_speed"),
        (lambda: prv.verdict(t_run=0.0), "t_run"),
        (lambda: prv.verdict(dq=-0.2), "dq"),
        (lambda: prv.verdict(max_steps=0), "max_steps"),
        (lambda: prv.frequencies(zeta=-0.1), "zeta"),
        (lambda: prv.frequencies(zeta=0.39, q_min=5.0, q_max=1.0), "q"),
    ],
)
def test_bad_input_is_a_value_error_naming_the_argument(call: Callable[[], Any], name: str) -> None:
    with pytest.raises(ValueError) as e:
        call()
    assert name in str(e.value)


def test_results_pickle_to_equal_results() -> None:
    results = [
        prv.ValvePoint(zeta=0.39, beta=12.0, q=5.0),
        prv.equilibrium(q=5.0),
        prv.stability(q=5.0, beta=12.0, zeta=0.39),
        prv.hopf_points(zeta=0.39, beta=12.0)[0],
        prv.cycles(zeta=0.39, beta=12.0, q_max=6.0, ntst=20),
        prv.safety_map(zeta=0.39, q=[1.0, 4.0], beta=[2.0, 8.0, 9.0], t_run=100.0),
        prv.simulate(q=5.0, beta=10.0, zeta=0.1, t_end=50.0, samples=50),
        prv.PhysicalValve.example(),
        prv.frequencies(zeta=0.39, points=5),
        prv.verdict(t_run=100.0),
    ]
    for r in results:
        back = pickle.loads(pickle.dumps(r))
        assert type(back) is type(r)
        assert back == r and back.to_dict() == r.to_dict()
        assert json.loads(r.to_json()) == r.to_dict()
        assert repr(r).startswith(type(r).__name__)
    sim, back_sim = results[6], pickle.loads(pickle.dumps(results[6]))
    assert np.array_equal(sim.y, back_sim.y)  # type: ignore[attr-defined]
    m, back_m = results[5], pickle.loads(pickle.dumps(results[5]))
    assert np.array_equal(m.codes, back_m.codes)  # type: ignore[attr-defined]


def test_the_signatures_carry_the_library_defaults() -> None:
    lib = json.loads(_prv.defaults_json())
    cycles = inspect.signature(prv.cycles).parameters
    for key, value in lib["cycles"].items():
        assert cycles[key].default == value, key
    assert inspect.signature(prv.safety_map).parameters["t_run"].default == lib["safety_map"]["t_run"]
    assert inspect.signature(prv.simulate).parameters["t_end"].default == lib["simulate"]["t_run"]
    verdict = inspect.signature(prv.verdict).parameters
    for key, value in lib["verdict"].items():
        assert verdict[key].default == value, key


def test_a_physical_valve_from_si_fields_is_the_valve_of_its_file() -> None:
    assert prv.PhysicalValve(**FIELDS).to_dict() == prv.PhysicalValve.from_toml(EXAMPLE).to_dict()


def test_progress_draws_a_tqdm_bar_to_the_end(capsys: Any) -> None:
    m = prv.safety_map(zeta=0.39, q=[1.0, 2.0, 3.0], beta=[1.0, 2.0], t_run=100.0, progress=True)
    err = capsys.readouterr().err
    assert "safety map" in err and "6/6" in err
    assert m.codes.shape == (2, 3)
    b = prv.cycles(zeta=0.39, beta=12.0, q_max=6.0, ntst=20, progress=True)
    assert "cycles" in capsys.readouterr().err
    assert b.termination is None


def test_pipe_hopf_defaults_and_bad_grid() -> None:
    lib = json.loads(_prv.pipe_hopf_defaults_json())
    params = inspect.signature(prv.pipe_hopf).parameters
    assert params["nodes"].default == lib["nodes"]
    assert params["spectrum_every"].default == lib["spectrum_every"]
    with pytest.raises(ValueError, match="beta"):
        prv.pipe_hopf(q=3.0, tau=0.25, zeta=0.39, phi=48.2, beta=[[1.0, 2.0]])


def test_the_stubs_name_every_public_name_and_each_has_a_docstring_with_units() -> None:
    stub = pathlib.Path(prv.__file__).with_name("__init__.pyi").read_text()
    for name in prv.__all__:
        assert f"import {name} as {name}" in stub, name
        doc = getattr(prv, name).__doc__ if name != "CLASS_NAMES" else "[-]"
        assert doc and "[-]" in doc, name
    assert pathlib.Path(prv.__file__).with_name("py.typed").exists()
