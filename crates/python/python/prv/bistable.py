"""Bistable ranges of flow rate where two attractors coexist (Section 4.3, Fig 6a), from
continuation: their ends are Hopf points, folds of smooth cycles or the boundary crisis of the
impacting attractor (located on its one-dimensional return map)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

from . import _prv
from ._result import Result, loads


@dataclass(frozen=True, eq=False)
class Bistability(Result):
    """The bistable ranges: ranges a list of (q_min, q_max) [-] pairs; details the CLI's range
    records (the mechanism at each end: ``"hopf"``, ``"fold_of_cycles"``,
    ``"boundary_crisis"``, …, and the attractors involved); hopf_q the Hopf points [-];
    folds_of_cycles and grazing_of_cycles [-]. ``to_dict()`` is
    ``prv bistability --format json``."""

    ranges: List[Tuple[float, float]]
    details: List[Dict[str, Any]]
    hopf_q: npt.NDArray[np.float64]
    folds_of_cycles: npt.NDArray[np.float64]
    grazing_of_cycles: npt.NDArray[np.float64]
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "Bistability":
        def floats(key: str) -> npt.NDArray[np.float64]:
            return np.array(data[key], dtype=np.float64)

        return cls(
            ranges=[(r["q_min"], r["q_max"]) for r in data["ranges"]],
            details=list(data["ranges"]),
            hopf_q=floats("hopf_q"),
            folds_of_cycles=floats("folds_of_cycles"),
            grazing_of_cycles=floats("grazing_of_cycles"),
            _raw=data,
        )


def bistability(
    zeta: float,
    beta: float,
    delta: float = 3.0,
    q_min: float = 0.5,
    q_max: float = 10.0,
    impact_q_start: Optional[float] = None,
) -> Bistability:
    """The bistable ranges at damping ratio ``zeta`` [-], stiffness ``beta`` [-] and set
    pressure ``delta`` [-] in q ∈ [q_min, q_max] [-]; with ``impact_q_start`` [-] the impacting
    periodic families continued from an emergency-opening run at that q are included:
    ``prv bistability``. Runs without the GIL (Ctrl-C raises ``KeyboardInterrupt`` when the run ends)."""
    return Bistability.from_dict(loads(_prv.bistability_json(zeta, beta, delta, q_min, q_max, impact_q_start)))
