"""Bautin points of a ζ contour (Fig 4) and the branches of impacting (chatter) periodic orbits
of the valve hitting its seat (Eqs 11–13 with the impact law of Eqs 22–24)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

from . import _prv
from ._progress import Bar
from ._result import Result, loads

_DEFAULTS = loads(_prv.defaults_json())["impact_cycles"]


@dataclass(frozen=True, eq=False)
class BautinPoint(Result):
    """A Bautin (generalised Hopf) point, where the first Lyapunov coefficient l1 vanishes on
    the contour ζ_min(q, β) = ζ (Eq 20) and the Hopf bifurcation changes from super- to
    subcritical: q the flow rate [-], beta the stiffness [-], omega the critical frequency [-]
    (times ω_n for rad/s), l2 the second Lyapunov coefficient."""

    q: float
    beta: float
    omega: float
    l2: float
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "BautinPoint":
        return cls(q=data["q"], beta=data["beta"], omega=data["omega"], l2=data["l2"], _raw=data)


def bautin_points(
    zeta: float,
    delta: float = 3.0,
    q_window: Tuple[float, float] = (0.1, 300.0),
    beta_window: Tuple[float, float] = (0.001, 500.0),
) -> List[BautinPoint]:
    """The Bautin points on the contour ζ_min(q, β) = ``zeta`` [-] (Eq 20) at set pressure
    ``delta`` [-], by continuing the Hopf curve in (q, β) within ``q_window`` [-] ×
    ``beta_window`` [-] from the first flow rate of the window where the contour has its lower
    boundary: ``prv bautin``. ``[p.to_dict() for p in ...]`` is its JSON. Runs without the GIL."""
    windows = ((q_window[0], q_window[1]), (beta_window[0], beta_window[1]))
    text = _prv.bautin_points_json(zeta, delta, windows)
    return [BautinPoint.from_dict(p) for p in loads(text)]


def _floats(rows: List[Dict[str, Any]], key: str) -> npt.NDArray[np.float64]:
    return np.array([r[key] for r in rows], dtype=np.float64)


@dataclass(frozen=True, eq=False)
class ImpactFamily(Result):
    """One family of impacting periodic orbits (the same number of impacts per period), one
    entry per orbit: q [-], period [-] (dimensionless; divide by ω_n for seconds), stable
    (every non-trivial multiplier of the hybrid monodromy inside the unit circle), physical (the
    orbit stays above the seat between its impacts), multiplier_moduli a (orbits × m) array of
    the multipliers' moduli; impacts and seated describe the family; special (folds, period
    doublings, grazing) and bistable (q ranges with the stable equilibrium) as dictionaries."""

    impacts: int
    seated: bool
    q: npt.NDArray[np.float64]
    period: npt.NDArray[np.float64]
    stable: npt.NDArray[np.bool_]
    physical: npt.NDArray[np.bool_]
    multiplier_moduli: npt.NDArray[np.float64]
    special: List[Dict[str, Any]]
    bistable: List[Dict[str, Any]]
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "ImpactFamily":
        points = data["points"]
        moduli = [p["multiplier_moduli"] for p in points]
        width = max((len(m) for m in moduli), default=0)
        table = np.full((len(points), width), np.nan)
        for i, m in enumerate(moduli):
            table[i, : len(m)] = m
        return cls(
            impacts=data["impacts"],
            seated=data["seated"],
            q=_floats(points, "q"),
            period=_floats(points, "period"),
            stable=np.array([p["stable"] for p in points], dtype=np.bool_),
            physical=np.array([p["physical"] for p in points], dtype=np.bool_),
            multiplier_moduli=table,
            special=list(data["special"]),
            bistable=list(data["bistable"]),
            _raw=data,
        )

    def __repr__(self) -> str:
        return f"ImpactFamily({self.impacts} impacts per period, {len(self.q)} orbits)"


@dataclass(frozen=True, eq=False)
class ImpactCycles(Result):
    """The impacting periodic orbits at (ζ, β, δ): families (a list of ``ImpactFamily``),
    bistable the q ranges [-] where a stable physical impacting orbit coexists with the stable
    equilibrium, hopf_q the Hopf points of the equilibrium in the range [-], failures, and
    termination ``None`` or ``"max_seconds"``. ``to_dict()`` is ``prv impact-cycles --format
    json``."""

    families: List[ImpactFamily]
    bistable: List[Dict[str, Any]]
    hopf_q: npt.NDArray[np.float64]
    failures: List[str]
    termination: Optional[str]
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "ImpactCycles":
        return cls(
            families=[ImpactFamily.from_dict(f) for f in data["families"]],
            bistable=list(data["bistable"]),
            hopf_q=np.array(data["hopf_q"], dtype=np.float64),
            failures=list(data["failures"]),
            termination=data.get("termination"),
            _raw=data,
        )

    def __repr__(self) -> str:
        return f"ImpactCycles({len(self.families)} families, bistable {self.bistable})"


def impact_cycles(
    zeta: float,
    beta: float,
    delta: float = 3.0,
    q_min: float = float(_DEFAULTS["q_min"]),
    q_max: float = float(_DEFAULTS["q_max"]),
    q_start: float = float(_DEFAULTS["q_start"]),
    beta_start: Optional[float] = None,
    doublings: int = 1,
    restitution: float = float(_DEFAULTS["restitution"]),
    stick_velocity: float = float(_DEFAULTS["stick_velocity"]),
    max_events: int = int(_DEFAULTS["max_events"]),
    max_seconds: Optional[float] = None,
    progress: bool = False,
) -> ImpactCycles:
    """The branches of impacting periodic orbits at damping ratio ``zeta`` [-], stiffness
    ``beta`` [-] and set pressure ``delta`` [-], continued in q ∈ [q_min, q_max] [-] from the
    orbit that the emergency opening settles on at ``q_start`` [-] (at ``beta_start`` [-] if
    given, then continued in β), with ``doublings`` rounds of period-doubling branch switching;
    the seat has restitution coefficient ``restitution`` e ∈ [0, 1] and sticks below the
    rebound velocity ``stick_velocity`` [-]; the starting orbit has at most ``max_events``
    events per period: ``prv impact-cycles``. ``max_seconds`` [s] stops early (the families so
    far are returned). Runs without the GIL; Ctrl-C stops it at its next step
    (``KeyboardInterrupt``); ``progress=True`` shows a tqdm bar of the steps."""
    if isinstance(doublings, bool) or not isinstance(doublings, int) or doublings < 0:
        raise ValueError(f"doublings must be a non-negative integer, got {doublings!r}")
    if isinstance(max_events, bool) or not isinstance(max_events, int) or max_events < 1:
        raise ValueError(f"max_events must be a positive integer, got {max_events!r}")
    with Bar(progress, "impact cycles") as bar:
        text = _prv.impact_cycles_json(
            (zeta, beta, delta),
            (q_start, beta_start, q_min, q_max),
            (restitution, stick_velocity, max_events, doublings),
            max_seconds,
            bar.callback(),
        )
    return ImpactCycles.from_dict(loads(text))
