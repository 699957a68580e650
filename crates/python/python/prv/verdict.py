"""The engineer's verdict on a physical valve (``prv verdict``): whether the valve as specified,
with its downstream pipe when it has one, opens safely, the reasons in words, the remedies each
checked by recomputing the verdict, and the margins in SI units."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

from . import _prv
from ._progress import Bar
from ._result import Result, loads
from .valves import PhysicalValve

_DEFAULTS = loads(_prv.defaults_json())["verdict"]


@dataclass(frozen=True, eq=False)
class Verdict(Result):
    """The verdict of a valve. sentence: the answer in one plain sentence; safe: whether the
    valve as specified (with its pipe when it has one) opens safely; reasons: the reasons in
    words; remedies: the changes that make it safe (``change``, ``current`` and ``needed`` in SI
    units: damping [N s/m], vessel_volume [m³], pipe length [m]), each with the ``check`` of the
    recomputed verdict; alone_safe and alone_reasons: the verdict of the valve without its pipe
    (``"unstable"``, ``"chatter"``, ``"irregular"``, ``"oscillation"``, ``"bistable"``,
    ``"simulation_failed"``); zeta, delta, beta, q: its dimensionless point [-]; zeta_min: the
    minimal damping ratio of Eq 20 [-]; si: the margins in SI units (keys ending in their unit,
    e.g. ``minimal_damping_n_s_per_m`` [N s/m], ``stable_vessel_volume_at_least_m3`` [m³]).
    ``to_dict()`` is ``prv verdict --format json``."""

    sentence: str
    safe: bool
    reasons: List[str]
    remedies: List[Dict[str, Any]]
    alone_safe: bool
    alone_reasons: List[str]
    zeta: float
    delta: float
    beta: float
    q: float
    zeta_min: float
    si: Dict[str, Any]
    _raw: Dict[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "Verdict":
        a, d = data["assessment"], data["dimensionless"]
        return cls(
            sentence=a["sentence"],
            safe=a["safe"],
            reasons=list(a["reasons"]),
            remedies=list(a["remedies"]),
            alone_safe=data["safe"],
            alone_reasons=list(data["reasons"]),
            zeta=d["zeta"],
            delta=d["delta"],
            beta=d["beta"],
            q=d["q"],
            zeta_min=data["zeta_min"],
            si=dict(data["si"]),
            _raw=data,
        )

    def __repr__(self) -> str:
        return f"Verdict(safe={self.safe}: {self.sentence!r})"


def verdict(
    valve: Optional[PhysicalValve] = None,
    t_run: float = float(_DEFAULTS["t_run"]),
    dq: float = float(_DEFAULTS["dq"]),
    max_steps: int = int(_DEFAULTS["max_steps"]),
    progress: bool = False,
) -> Verdict:
    """The verdict of ``valve`` (default: the built-in valve, ``PhysicalValve.example()``) at
    its own point: linear stability (Eq 19), the emergency opening (0, 0, δ) simulated for
    ``t_run`` [-] (dimensionless time), the bistability sweep in steps ``dq`` [-], with a pipe
    the DDAE's roots (Eqs 34–37) and stable pipe lengths [m] (Eq 56), and the checked remedies;
    each simulation may take ``max_steps`` integrator steps: ``prv verdict --t-run T --dq D
    --max-steps N``. Runs without the GIL (Ctrl-C raises ``KeyboardInterrupt`` when it ends);
    ``progress=True`` shows a tqdm bar."""
    toml = (valve if valve is not None else PhysicalValve.example()).toml
    with Bar(progress, "verdict") as bar:
        text = _prv.verdict_json_text(toml, (t_run, dq, max_steps), bar.callback())
    return Verdict.from_dict(loads(text))
