"""Long computations release the GIL (other Python threads run meanwhile; two maps in two
threads take about the time of one) and return to Python on Ctrl-C with KeyboardInterrupt."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from typing import Any, Dict, List, Tuple

import numpy as np
import pytest

import prv

# a map of ~50 ms on one thread of an idle machine
Q = np.linspace(0.5, 12.0, 6)
BETA = np.linspace(0.5, 15.0, 5)


def one_map() -> Any:
    return prv.safety_map(zeta=0.39, q=Q, beta=BETA, t_run=600.0, threads=1)


def one_long_map() -> Any:
    """A 20 × 20 map of ~1 s on one thread of an idle machine: long against the 1 ms ticks of
    the test below, whatever the machine's speed (the short map's 50 ms gave ~46 ticks)."""
    q = np.linspace(0.5, 12.0, 20)
    beta = np.linspace(0.5, 15.0, 20)
    return prv.safety_map(zeta=0.39, q=q, beta=beta, t_run=1000.0, threads=1)


def test_python_threads_run_while_a_map_computes() -> None:
    done: Dict[str, Any] = {}
    worker = threading.Thread(target=lambda: done.setdefault("map", one_long_map()))
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    # holding the GIL for the whole map would leave the loop a handful of ticks at most
    assert ticks > 50, ticks
    assert done["map"].codes.shape == (20, 20)


def timed_map(spans: List[Tuple[float, float]]) -> Any:
    start = time.perf_counter()
    m = one_map()
    spans.append((start, time.perf_counter()))
    return m


def two_maps_in_two_threads() -> Tuple[float, List[Tuple[float, float]]]:
    """(wall time, the maps' (start, end) spans) of two maps in two threads."""
    spans: List[Tuple[float, float]] = []
    threads = [threading.Thread(target=timed_map, args=(spans,)) for _ in range(2)]
    start = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return time.perf_counter() - start, spans


def test_two_maps_in_two_threads_run_at_the_same_time() -> None:
    _, spans = two_maps_in_two_threads()
    (s1, e1), (s2, e2) = spans
    overlap = min(e1, e2) - max(s1, s2)
    # a held GIL would run them one after the other (no overlap), whatever the machine's load
    assert overlap > 0.5 * min(e1 - s1, e2 - s2), spans


def test_two_maps_in_two_threads_take_about_the_time_of_one() -> None:
    cores = os.cpu_count() or 1
    if cores < 2 or os.getloadavg()[0] > cores - 0.5:
        # other work holds the cores: the pair cannot run at full speed side by side (the
        # overlap test above still shows the GIL released)
        pytest.skip(f"needs two idle cores (load {os.getloadavg()[0]:.1f} on {cores})")
    first = one_map()  # warm up
    ratios = []
    # best of three: the machine may be busy with other work
    for _ in range(3):
        start = time.perf_counter()
        one_map()
        one = time.perf_counter() - start
        pair, _ = two_maps_in_two_threads()
        ratios.append(pair / one)
    # on 2 cores the pair takes about the time of one (held GIL: twice), with slack
    assert min(ratios) < 1.6, ratios
    assert one_map() == first


LONG_MAP = """
import numpy as np, prv, sys
print("started", flush=True)
try:
    prv.safety_map(zeta=0.39, q=np.linspace(0.5, 12, 60), beta=np.linspace(0.1, 15, 60))
except KeyboardInterrupt:
    print("interrupted", flush=True)
    print(prv.equilibrium(q=5.0).y1, flush=True)
    raise
"""


def test_ctrl_c_stops_a_long_map_promptly_with_keyboard_interrupt() -> None:
    child = subprocess.Popen(
        [sys.executable, "-c", LONG_MAP],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert child.stdout is not None
    assert child.stdout.readline().strip() == "started"
    time.sleep(1.5)
    assert child.poll() is None, "the map (3600 points) is still running"
    sent = time.perf_counter()
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=60)
    elapsed = time.perf_counter() - sent
    assert child.returncode != 0
    assert "KeyboardInterrupt" in err
    lines = out.split()
    assert lines[0] == "interrupted"
    # the interpreter is fine afterwards: the next call gives the equilibrium
    assert float(lines[1]) == prv.equilibrium(q=5.0).y1
    assert elapsed < 10.0, elapsed


LONG_IMPACT_CYCLES = """
import prv
print("started", flush=True)
try:
    prv.impact_cycles(zeta=0.39, beta=12.0, beta_start=6.0, doublings=2)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    raise
"""


def test_ctrl_c_stops_impact_cycles_at_their_next_step() -> None:
    # the branches take a minute and more; the continuation looks at the stop request each step
    child = subprocess.Popen(
        [sys.executable, "-c", LONG_IMPACT_CYCLES],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert child.stdout is not None
    assert child.stdout.readline().strip() == "started"
    time.sleep(2.0)
    assert child.poll() is None, "the impacting branches are still being continued"
    sent = time.perf_counter()
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=120)
    elapsed = time.perf_counter() - sent
    assert child.returncode != 0
    assert "KeyboardInterrupt" in err
    assert out.split()[0] == "interrupted"
    assert elapsed < 20.0, elapsed
