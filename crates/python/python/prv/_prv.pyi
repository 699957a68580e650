"""Type stubs of the native module ``prv._prv`` (crates/python/src): each function returns the
JSON text of the matching ``prv`` command."""

from typing import Callable, List, Optional, Tuple

_Progress = Optional[Callable[[int, int], None]]

def check_valve_point(zeta: float, delta: float, beta: float, q: float) -> str: ...
def equilibrium_json(q: float, delta: float) -> str: ...
def stability_json(q: float, beta: float, zeta: float, delta: float) -> str: ...
def hopf_points_json(zeta: float, beta: float, delta: float, q_min: float, q_max: float) -> str: ...
def cycles_json(
    zeta: float,
    beta: float,
    delta: float,
    mesh: Tuple[float, float, int, int],
    max_seconds: Optional[float] = None,
    progress: _Progress = None,
) -> str: ...
def safety_map_json(
    zeta: float,
    delta: float,
    axes: Tuple[List[float], List[float]],
    t_run: float,
    threads: Optional[int] = None,
    progress: _Progress = None,
) -> str: ...
def bistability_json(
    zeta: float,
    beta: float,
    delta: float,
    q_min: float,
    q_max: float,
    impact_q_start: Optional[float] = None,
) -> str: ...
def class_codes_json() -> str: ...
def pipe_hopf_json(
    case: Tuple[float, float, float, float],
    tau: float,
    beta: Optional[List[float]],
    stiffness: Optional[float],
    spectrum: Tuple[int, int],
) -> str: ...
def pipe_hopf_defaults_json() -> str: ...
def simulate_json(
    point: Tuple[float, float, float, float], run: Tuple[float, str, int]
) -> str: ...
def example_valve_toml() -> str: ...
def convert_json(toml: str) -> str: ...
def defaults_json() -> str: ...
def bautin_points_json(
    zeta: float, delta: float, windows: Tuple[Tuple[float, float], Tuple[float, float]]
) -> str: ...
def impact_cycles_json(
    point: Tuple[float, float, float],
    start: Tuple[float, Optional[float], float, float],
    search: Tuple[float, float, int, int],
    max_seconds: Optional[float] = None,
    progress: _Progress = None,
) -> str: ...
def pipe_cycles_json(
    case: Tuple[float, float, float, float],
    tau: float,
    stiffness: Optional[float],
    mesh: Tuple[float, float, int, int, int],
) -> str: ...
def sweep_json_text(
    point: Tuple[float, float, float],
    grid: Tuple[float, float, float, float],
    down_from_up: bool,
    progress: _Progress = None,
) -> str: ...
def verdict_json_text(
    toml: str, runs: Tuple[float, float, int], progress: _Progress = None
) -> str: ...
def frequencies_json_text(zeta: float, delta: float, q: Tuple[float, float, int]) -> str: ...
