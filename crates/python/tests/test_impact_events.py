"""The seat impacts of a simulation: as many as the CLI counts, and where the sampled lift says
they are (a second method: the dense output's lift y1 just before each impact against the
impact velocity, by Taylor's theorem)."""

from __future__ import annotations

import pickle
from typing import Any

import numpy as np

import prv


def test_the_impacts_are_the_cli_s_count(cli: Any, tmp_path: Any) -> None:
    ref = cli(
        "simulate", "--q", "5.0", "--beta", "10.0", "--zeta", "0.1", "--t-end", "200",
        "--samples", "500", "--out", str(tmp_path),
    )
    py = prv.simulate(q=5.0, beta=10.0, zeta=0.1, t_end=200.0, samples=500)
    assert ref["impacts_total"] > 0
    assert py.impact_times.shape == py.impact_velocities.shape == (ref["impacts_total"],)
    assert np.all(np.diff(py.impact_times) > 0)
    assert np.all((py.impact_times > 0) & (py.impact_times <= 200.0))
    assert np.all(py.impact_velocities < 0)
    again = pickle.loads(pickle.dumps(py))
    assert np.array_equal(again.impact_times, py.impact_times)
    assert np.array_equal(again.impact_velocities, py.impact_velocities)


def test_the_lift_before_each_impact_is_its_velocity_times_the_time_left() -> None:
    # y1(t_i) = 0 at an impact, so y1(t_k) = −y2⁻ (t_i − t_k) + r with |r| ≤ ½ max|y1''| h²,
    # h = t_i − t_k, for the last sample t_k before it (a free flight since the previous event)
    n = 100_001
    run = prv.simulate(q=5.0, beta=10.0, zeta=0.1, t_end=100.0, samples=n)
    dt = run.t[1] - run.t[0]
    free = run.mode == 0
    second = np.abs(np.diff(run.y[:, 0], 2)) / dt**2
    curvature = 2.0 * second[free[1:-1] & free[:-2] & free[2:]].max()
    checked = 0
    previous = -np.inf
    for t_i, v in zip(run.impact_times, run.impact_velocities):
        k = int(np.searchsorted(run.t, t_i)) - 1
        h = t_i - run.t[k]
        if k >= 0 and run.t[k] > previous and free[k] and h > 0:
            lift = run.y[k, 0]
            assert abs(lift + v * h) <= 0.5 * curvature * h**2 + 1e-9, (t_i, v, lift, h)
            checked += 1
        previous = t_i
    assert checked >= 1
