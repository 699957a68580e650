"""The critical vibration frequencies against the flow rate (Fig 7, ``prv frequencies``): ω₁ < ω₂
of Eq 39, which depend neither on the pipe (τ, φ) nor on β, and the frequencies of the
vessel–valve ODE's Hopf points on the contour ζ_min(q, β) = ζ, each checked against the other."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np
import numpy.typing as npt

from . import _prv
from ._result import Result, loads


def _values(items: List[Any]) -> npt.NDArray[np.float64]:
    return np.array([np.nan if v is None else v for v in items], dtype=np.float64)


def _hopf(rows: List[Dict[str, Any]], side: str, key: str) -> npt.NDArray[np.float64]:
    return _values([None if r[side] is None else r[side][key] for r in rows])


@dataclass(frozen=True, eq=False)
class Frequencies(Result):
    """The frequencies over the flow rates q (n,) [-]: omega_1 and omega_2 (n,) of Eq 39 [-]
    (dimensionless angular frequencies, ω / ω_n; NaN where Eq 39 has no real root); on the lower
    (``lower_*``, frequency ω₁) and upper (``upper_*``, ω₂) stability boundary of the contour the
    stiffness beta [-] and the Hopf frequency omega [-] of the ODE (NaN where there is none);
    max_difference (n,) the larger |ω_Hopf − ω_Eq39| [-] at each q.
    ``to_dict()`` is ``{"rows": …}`` with the rows of ``prv frequencies --format json``."""

    q: npt.NDArray[np.float64]
    omega_1: npt.NDArray[np.float64]
    omega_2: npt.NDArray[np.float64]
    lower_beta: npt.NDArray[np.float64]
    lower_omega: npt.NDArray[np.float64]
    upper_beta: npt.NDArray[np.float64]
    upper_omega: npt.NDArray[np.float64]
    max_difference: npt.NDArray[np.float64]
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "Frequencies":
        rows = data["rows"]
        return cls(
            q=_values([r["q"] for r in rows]),
            omega_1=_values([r["omega_1"] for r in rows]),
            omega_2=_values([r["omega_2"] for r in rows]),
            lower_beta=_hopf(rows, "hopf_lower", "beta"),
            lower_omega=_hopf(rows, "hopf_lower", "omega"),
            upper_beta=_hopf(rows, "hopf_upper", "beta"),
            upper_omega=_hopf(rows, "hopf_upper", "omega"),
            max_difference=_values([r["max_difference"] for r in rows]),
            _raw=data,
        )

    def largest_difference(self) -> Optional[float]:
        """The largest |ω_Hopf − ω_Eq39| [-] over the flow rates (``None`` without Hopf points)."""
        known = self.max_difference[~np.isnan(self.max_difference)]
        return float(known.max()) if known.size else None

    def __repr__(self) -> str:
        return f"Frequencies({len(self.q)} flow rates, max |ω_Hopf − ω_Eq39| = {self.largest_difference()})"


def frequencies(
    zeta: float, q_min: float = 0.25, q_max: float = 20.0, points: int = 80, delta: float = 3.0
) -> Frequencies:
    """The critical frequencies at damping ratio ``zeta`` [-] and set pressure ``delta`` [-] on
    ``points`` uniform flow rates q ∈ [q_min, q_max] [-] (the CLI's default axis 0.25:20:80):
    ω₁, ω₂ of Eq 39 and the Hopf frequencies of the ODE on the contour ζ_min(q, β) = ζ (Eq 20)
    at the lower and upper boundary β₁(q) ≤ β₂(q) (Eq 19): ``prv frequencies --zeta Z --q
    A:B:N``."""
    rows = loads(_prv.frequencies_json_text(zeta, delta, (q_min, q_max, points)))
    return Frequencies.from_dict({"rows": rows})
