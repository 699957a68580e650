"""The brute-force bifurcation diagram in q of Section 4.3 (Figs 5–6): at each flow rate a
simulation started from the end of the previous one, up and down, with the bistable ranges where
the two sweeps settle on different attractors."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List

import numpy as np
import numpy.typing as npt

from . import _prv
from ._progress import Bar
from ._result import Result, loads

_T_RUN = float(loads(_prv.defaults_json())["simulate"]["t_run"])


def _column(rows: List[Dict[str, Any]], key: str) -> npt.NDArray[np.float64]:
    """A column of the steps; NaN where the step failed (or, for period, is not periodic)."""
    return np.array([np.nan if r[key] is None else r[key] for r in rows], dtype=np.float64)


@dataclass(frozen=True, eq=False)
class Sweep(Result):
    """A sweep up and down in q at (ζ, β, δ): q (n,) the grid [-]; for each direction
    (``up_*`` increasing q from the equilibrium, ``down_*`` decreasing q) the lift range
    y1_min / y1_max [-] and the period [-] (NaN if not periodic or failed) of the settled state
    and its class (``"equilibrium"``, ``"oscillation"``, ``"chatter"``, ``"irregular"``,
    ``None`` for a failed step); bistable the q ranges [-] where the two sweeps differ, hopf the
    Hopf points of Eq 20 on the grid, grazing_up / grazing_down the grazing estimates.
    ``to_dict()`` is ``prv sweep --format json`` without its ``files`` and ``cycle_branch``."""

    q: npt.NDArray[np.float64]
    up_y1_min: npt.NDArray[np.float64]
    up_y1_max: npt.NDArray[np.float64]
    up_period: npt.NDArray[np.float64]
    up_class: List[Any]
    down_y1_min: npt.NDArray[np.float64]
    down_y1_max: npt.NDArray[np.float64]
    down_period: npt.NDArray[np.float64]
    down_class: List[Any]
    bistable: List[Dict[str, Any]]
    hopf: List[Dict[str, Any]]
    grazing_up: Any
    grazing_down: Any
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "Sweep":
        up, down = data["up"], data["down"]
        return cls(
            q=_column(up, "q"),
            up_y1_min=_column(up, "y1_min"),
            up_y1_max=_column(up, "y1_max"),
            up_period=_column(up, "period"),
            up_class=[r["class"] for r in up],
            down_y1_min=_column(down, "y1_min"),
            down_y1_max=_column(down, "y1_max"),
            down_period=_column(down, "period"),
            down_class=[r["class"] for r in down],
            bistable=list(data["bistable"]),
            hopf=list(data["hopf"]),
            grazing_up=data["grazing_up"],
            grazing_down=data["grazing_down"],
            _raw=data,
        )

    def __repr__(self) -> str:
        ranges = [(b["q_min"], b["q_max"]) for b in self.bistable]
        return f"Sweep({len(self.q)} flow rates, bistable {ranges})"


def sweep(
    zeta: float,
    beta: float,
    q_min: float,
    q_max: float,
    dq: float = 0.2,
    delta: float = 3.0,
    t_run: float = _T_RUN,
    down_from_up: bool = False,
    progress: bool = False,
) -> Sweep:
    """The sweep at damping ratio ``zeta`` [-], stiffness ``beta`` [-] and set pressure
    ``delta`` [-] over q ∈ [q_min, q_max] [-] in steps ``dq`` [-] (the paper's 0.2), each step a
    simulation of ``t_run`` [-] (dimensionless time; the first half discarded) started from the
    previous step's end; the down sweep starts from the emergency opening at q_max, or with
    ``down_from_up`` from the end of the up sweep (the paper's order): ``prv sweep`` (both
    sweeps listed by increasing q, so ``q``, ``up_*`` and ``down_*`` line up). Runs without the
    GIL (Ctrl-C raises ``KeyboardInterrupt`` when it ends); ``progress=True`` shows a tqdm bar."""
    with Bar(progress, "sweep") as bar:
        text = _prv.sweep_json_text((zeta, beta, delta), (q_min, q_max, dq, t_run), down_from_up, bar.callback())
    return Sweep.from_dict(loads(text))
