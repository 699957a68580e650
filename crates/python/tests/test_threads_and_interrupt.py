"""Long computations release the GIL (other Python threads run meanwhile; two maps in two
threads take about the time of one) and return to Python on Ctrl-C with KeyboardInterrupt."""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
import time
from typing import Any, Dict, List

import numpy as np

import prv

# a map of ~1 s on one thread of an idle machine
Q = np.linspace(0.5, 12.0, 6)
BETA = np.linspace(0.5, 15.0, 5)


def one_map() -> Any:
    return prv.safety_map(zeta=0.39, q=Q, beta=BETA, t_run=600.0, threads=1)


def test_python_threads_run_while_a_map_computes() -> None:
    done: Dict[str, Any] = {}
    worker = threading.Thread(target=lambda: done.setdefault("map", one_map()))
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    # holding the GIL for the whole map would leave the loop a handful of ticks at most
    assert ticks > 50, ticks
    assert done["map"].codes.shape == (5, 6)


def test_two_maps_in_two_threads_take_about_the_time_of_one() -> None:
    one_map()  # warm up
    start = time.perf_counter()
    first = one_map()
    second = one_map()
    sequential = time.perf_counter() - start
    results: List[Any] = []
    threads = [threading.Thread(target=lambda: results.append(one_map())) for _ in range(2)]
    start = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    parallel = time.perf_counter() - start
    # one map takes sequential / 2; on 2 cores the pair takes about that, with slack for a busy
    # machine (held GIL: the pair would take the sequential time)
    assert parallel < 1.6 * sequential / 2, (parallel, sequential)
    assert all(r == first for r in results) and first == second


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
