"""The parameter point and the closed forms of the vessel–valve system: the equilibrium (Eq 15)
and its linear stability (Eqs 17–20). All quantities are dimensionless (Eqs 9–10 of the paper:
lift y1 = z / z_ref, velocity y2, vessel pressure y3 = p / p_ref, time T = ω_n t)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict

import numpy as np
import numpy.typing as npt

from . import _prv
from ._result import Result, loads


@dataclass(frozen=True, eq=False)
class ValvePoint(Result):
    """A parameter point of the vessel–valve model (Eqs 11–13), validated on construction.

    zeta: damping ratio ζ [-], ≥ 0; delta: set pressure δ = p_set / p0 [-], > 0 (the paper's 3);
    beta: system stiffness β [-], > 0; q: inlet flow rate q = Q_in / Q_ref [-], > 0.
    A field out of its domain raises ``ValueError`` naming it."""

    zeta: float
    delta: float = 3.0
    beta: float = 1.0
    q: float = 1.0
    _raw: Dict[str, Any] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        raw = loads(_prv.check_valve_point(self.zeta, self.delta, self.beta, self.q))
        object.__setattr__(self, "_raw", raw)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "ValvePoint":
        return cls(zeta=data["zeta"], delta=data["delta"], beta=data["beta"], q=data["q"])


@dataclass(frozen=True, eq=False)
class Equilibrium(Result):
    """The open-valve equilibrium (Eq 15): lift y1 [-], velocity y2 = 0 [-] and vessel pressure
    y3 [-] (dimensionless; multiply by z_ref, v_ref, p_ref of ``PhysicalValve.scales`` for SI)."""

    y1: float
    y2: float
    y3: float
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "Equilibrium":
        return cls(y1=data["y1"], y2=data["y2"], y3=data["y3"], _raw=data)


def equilibrium(q: float, delta: float = 3.0) -> Equilibrium:
    """The open-valve equilibrium (Eq 15) at inlet flow rate ``q`` [-] (> 0) and set pressure
    ``delta`` [-] (> 0): ``prv equilibrium --q Q``."""
    return Equilibrium.from_dict(loads(_prv.equilibrium_json(q, delta)))


@dataclass(frozen=True, eq=False)
class Stability(Result):
    """Linear stability of the equilibrium (Eqs 17–20).

    eigenvalues: the three roots λ of the characteristic polynomial (Eq 17), complex, in units
    of ω_n; h2: the Hurwitz determinant H2 (Eq 19, stable iff > 0); zeta_min: the least damping
    ratio of stability ζ_min(q, β) (Eq 20) [-]; omega: the frequency of the critical pair at
    ζ = ζ_min [-]; stable: whether the equilibrium is asymptotically stable."""

    eigenvalues: npt.NDArray[np.complex128]
    h2: float
    zeta_min: float
    omega: float
    stable: bool
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "Stability":
        eig = np.array([complex(e["re"], e["im"]) for e in data["eigenvalues"]], dtype=np.complex128)
        return cls(
            eigenvalues=eig,
            h2=data["h2"],
            zeta_min=data["zeta_min"],
            omega=data["omega"],
            stable=data["stable"],
            _raw=data,
        )


def stability(q: float, beta: float, zeta: float, delta: float = 3.0) -> Stability:
    """Linear stability (Eqs 17–20) at flow rate ``q`` [-], stiffness ``beta`` [-], damping ratio
    ``zeta`` [-] and set pressure ``delta`` [-]: ``prv stability``."""
    return Stability.from_dict(loads(_prv.stability_json(q, beta, zeta, delta)))
