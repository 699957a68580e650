"""One simulation of the vessel–valve model with seat impacts (Eqs 11–13 with the seat of
Eqs 22–24) and the classified steady state of its last half (Section 4.3)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Optional

import numpy as np
import numpy.typing as npt

from . import _prv
from ._result import Result, loads


@dataclass(frozen=True, eq=False)
class Simulation(Result):
    """A run: t (n,) the sample times [-] (dimensionless, T = ω_n t), y (n, 3) the state
    (y1 lift, y2 velocity, y3 vessel pressure) [-], mode (n,) 0 free / 1 seated; the steady
    state of the last half: steady_class (``"equilibrium"``, ``"oscillation"``, ``"chatter"``,
    ``"irregular"``), settled, y1_min / y1_max [-], impacts (per period if periodic), period
    [-] (``None`` if not periodic), impacts_total (over the whole run), steps (integrator
    steps). ``to_dict()`` is ``prv simulate --format json`` without its file list."""

    t: npt.NDArray[np.float64]
    y: npt.NDArray[np.float64]
    mode: npt.NDArray[np.int64]
    impact_times: npt.NDArray[np.float64]
    impact_velocities: npt.NDArray[np.float64]
    steady_class: str
    settled: bool
    y1_min: float
    y1_max: float
    impacts: int
    period: Optional[float]
    impacts_total: int
    steps: int
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "Simulation":
        """The run from its ``to_dict()`` plus its ``series`` rows (t, y1, y2, y3, mode) and
        ``impact_events`` rows (t, y2⁻)."""
        rows = np.array(data["series"], dtype=np.float64).reshape(-1, 5)
        events = np.array(data.get("impact_events", []), dtype=np.float64).reshape(-1, 2)
        summary = {k: v for k, v in data.items() if k not in ("series", "impact_events")}
        return cls(
            t=rows[:, 0].copy(),
            y=rows[:, 1:4].copy(),
            mode=rows[:, 4].astype(np.int64),
            impact_times=events[:, 0].copy(),
            impact_velocities=events[:, 1].copy(),
            steady_class=summary["class"],
            settled=summary["settled"],
            y1_min=summary["y1_min"],
            y1_max=summary["y1_max"],
            impacts=summary["impacts"],
            period=summary["period"],
            impacts_total=summary["impacts_total"],
            steps=summary["steps"],
            _raw=summary,
        )

    def __reduce__(self) -> Any:
        rows = np.column_stack([self.t, self.y, self.mode]).tolist()
        events = np.column_stack([self.impact_times, self.impact_velocities]).tolist()
        return (type(self).from_dict, ({**self.to_dict(), "series": rows, "impact_events": events},))

    def __repr__(self) -> str:
        return (
            f"Simulation({len(self.t)} samples to t = {self.t[-1]:.6g}: {self.steady_class}, "
            f"{self.impacts_total} impacts)"
        )


def simulate(
    q: float,
    beta: float,
    zeta: float,
    delta: float = 3.0,
    t_end: float = 1000.0,
    start: str = "emergency",
    samples: int = 20000,
) -> Simulation:
    """One run at flow rate ``q`` [-], stiffness ``beta`` [-], damping ratio ``zeta`` [-], set
    pressure ``delta`` [-] from ``start`` (``"emergency"``: the emergency opening y = (0, 0, δ);
    ``"equilibrium"``: the equilibrium of Eq 15 with the lift raised by 15 %) to ``t_end`` [-]
    (dimensionless time), sampled at ``samples`` times: ``prv simulate``. Runs without the GIL (Ctrl-C raises ``KeyboardInterrupt`` when the run ends)."""
    text = _prv.simulate_json((zeta, delta, beta, q), (t_end, start, samples))
    return Simulation.from_dict(loads(text))
