"""A physical valve in SI units and its dimensionless parameters and reference scales (Eqs 1, 2,
9, 10, 14, 38 of the paper)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Dict, Optional, Union

from . import _prv
from ._result import Result, loads
from .closed_forms import ValvePoint


def _toml_value(value: Union[float, int, str]) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return repr(float(value))


def _toml_text(fields: Dict[str, Any]) -> str:
    lines = []
    tables = []
    for key, value in fields.items():
        if isinstance(value, dict):
            tables.append(f"[{key}]")
            tables.extend(f"{k} = {_toml_value(v)}" for k, v in value.items())
        else:
            lines.append(f"{key} = {_toml_value(value)}")
    return "\n".join(lines + tables) + "\n"


@dataclass(frozen=True, eq=False, init=False)
class PhysicalValve(Result):
    """A direct spring operated relief valve on a vessel, in SI units (the fields of
    ``examples/valve.toml``: mass [kg], stiffness [N/m], damping [N s/m], set_pressure [Pa] or
    precompression [m], disc_area [m²], seat_diameter [m], discharge_coefficient [-], density
    [kg/m³], bulk_modulus [Pa], vessel_volume [m³], inlet_flow [m³/s], ambient_pressure [Pa],
    restitution [-], and an optional ``pipe={"length": m, "sound_speed": m/s, "area": m²}``).

    ``PhysicalValve(**si_fields)``, ``PhysicalValve.from_toml(path)`` or
    ``PhysicalValve.example()`` (the CLI's built-in valve); a bad field raises ``ValueError``
    naming it. ``to_dict()`` is ``prv convert --format json``."""

    toml: str
    _raw: Dict[str, Any] = field(init=False, repr=False)

    def __init__(self, toml: Optional[str] = None, **si_fields: Any) -> None:
        if toml is None:
            toml = _toml_text(si_fields)
        elif si_fields:
            raise ValueError("give either toml text or SI fields, not both")
        object.__setattr__(self, "toml", toml)
        object.__setattr__(self, "_raw", loads(_prv.convert_json(toml)))

    @classmethod
    def from_toml(cls, path: Union[str, "os.PathLike[str]"]) -> "PhysicalValve":
        """The valve described by the TOML file at ``path`` (SI units)."""
        with open(path, encoding="utf-8") as f:
            return cls(f.read())

    @classmethod
    def example(cls) -> "PhysicalValve":
        """The built-in valve (``prv convert`` without ``--config``)."""
        return cls(_prv.example_valve_toml())

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "PhysicalValve":
        return cls(data["toml"])

    def to_dict(self) -> Dict[str, Any]:
        """``prv convert --format json`` of the valve."""
        return super().to_dict()

    def __reduce__(self) -> Any:
        return (type(self), (self.toml,))

    def dimensionless(self) -> Dict[str, Optional[float]]:
        """The dimensionless parameters: zeta ζ, delta δ, beta β, q (Eqs 9, 10, 14) and, with a
        pipe, tau τ = 2 l ω_n / a and phi φ (Eq 38); ``None`` without a pipe."""
        return dict(self._raw["dimensionless"])

    def scales(self) -> Dict[str, float]:
        """The reference scales: omega_n_rad_per_s ω_n [rad/s], natural_frequency_hz [Hz],
        z_ref_m [m], v_ref_m_per_s [m/s], p_ref_pa [Pa], q_ref_m3_per_s [m³/s]."""
        return dict(self._raw["scales"])

    def valve_point(self) -> ValvePoint:
        """The valve's dimensionless point (ζ, δ, β, q)."""
        d = self._raw["dimensionless"]
        return ValvePoint(zeta=d["zeta"], delta=d["delta"], beta=d["beta"], q=d["q"])
