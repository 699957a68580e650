"""Emergency-opening maps (Section 4.3): the steady state reached from the emergency opening
y = (0, 0, δ) over a (q, β) grid at fixed ζ, classified as equilibrium / oscillation / chatter /
irregular."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np
import numpy.typing as npt

from . import _prv
from ._progress import Bar
from ._result import Result, loads

CLASS_NAMES: Dict[int, str] = {int(code): str(name) for code, name in loads(_prv.class_codes_json())}
"""The class codes of ``SafetyMap.codes``: 0 equilibrium, 1 oscillation (no impacts), 2 chatter
(periodic, with impacts), 3 irregular (no period found), −1 a failed simulation."""


@dataclass(frozen=True, eq=False)
class SafetyMap(Result):
    """An emergency-opening map: q (nq,) and beta (nβ,) the axes [-]; codes (nβ, nq) the class
    code of each cell (``CLASS_NAMES``), safe (nβ, nq) whether the opening reaches a linearly
    stable equilibrium (Eq 19), linearly_stable (nβ, nq); summary the counts per class.
    ``to_dict()`` is the CLI's ``safety_map_zeta_Z.json`` without its file list."""

    zeta: float
    delta: float
    q: npt.NDArray[np.float64]
    beta: npt.NDArray[np.float64]
    codes: npt.NDArray[np.int8]
    safe: npt.NDArray[np.bool_]
    linearly_stable: npt.NDArray[np.bool_]
    summary: Dict[str, int]
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "SafetyMap":
        """The map from its ``to_dict()``; the axes are read off the grid (row by row in β)."""
        grid = data["grid"]
        nq = next((k for k, g in enumerate(grid) if g["beta"] != grid[0]["beta"]), len(grid))
        q = [g["q"] for g in grid[:nq]]
        beta = [g["beta"] for g in grid[::nq]] if nq else []
        return cls.on_axes(data, q, beta)

    @classmethod
    def on_axes(cls, data: Dict[str, Any], q: List[float], beta: List[float]) -> "SafetyMap":
        """The map from its ``to_dict()`` and its axes."""
        grid = data["grid"]
        codes_of = {name: code for code, name in CLASS_NAMES.items()}
        shape = (len(beta), len(q))

        def cells(values: List[Any], dtype: Any) -> Any:
            return np.array(values, dtype=dtype).reshape(shape)

        return cls(
            zeta=data["zeta"],
            delta=data["delta"],
            q=np.array(q, dtype=np.float64),
            beta=np.array(beta, dtype=np.float64),
            codes=cells([codes_of[g["class"] or "failed"] for g in grid], np.int8),
            safe=cells([g["safe"] for g in grid], np.bool_),
            linearly_stable=cells([bool(g["linearly_stable"]) for g in grid], np.bool_),
            summary=dict(data["summary"]),
            _raw=data,
        )

    def __reduce__(self) -> Any:
        return (type(self).on_axes, (self.to_dict(), self.q.tolist(), self.beta.tolist()))

    def __repr__(self) -> str:
        return f"SafetyMap(zeta={self.zeta}, {len(self.q)} × {len(self.beta)} points, summary={self.summary})"


def safety_map(
    zeta: float,
    q: npt.ArrayLike,
    beta: npt.ArrayLike,
    delta: float = 3.0,
    t_run: float = 1000.0,
    threads: Optional[int] = None,
    progress: bool = False,
) -> SafetyMap:
    """The emergency-opening map at damping ratio ``zeta`` [-] and set pressure ``delta`` [-]
    over the flow rates ``q`` [-] × stiffnesses ``beta`` [-] (1-D arrays, each value > 0): one
    simulation with impacts of ``t_run`` [-] per cell (first half discarded), classified; the
    cells run in parallel on ``threads`` threads (default: every core, as ``prv safety-map``).
    ``progress=True`` shows a tqdm bar. Runs without the GIL; Ctrl-C raises
    ``KeyboardInterrupt``."""
    qs = np.asarray(q, dtype=np.float64)
    bs = np.asarray(beta, dtype=np.float64)
    for name, values in (("q", qs), ("beta", bs)):
        if values.ndim != 1:
            raise ValueError(f"{name} must be a 1-D array, got shape {values.shape}")
    with Bar(progress, "safety map") as bar:
        text = _prv.safety_map_json(
            zeta, delta, (qs.tolist(), bs.tolist()), t_run, threads, bar.callback()
        )
    return SafetyMap.on_axes(loads(text), qs.tolist(), bs.tolist())
