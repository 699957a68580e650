"""The 50 × 50 emergency-opening map from Python and from the CLI, interleaved: wall time and CPU
time (user + system, of the child or of this process) each (BENCHMARKS.md). Usage: python benches/safety_map_timing.py [ROUNDS] [T_RUN]; the CLI is
$PRV_BIN or the workspace's target/release/prv."""

from __future__ import annotations

import os
import resource
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import prv

ROOT = pathlib.Path(__file__).resolve().parents[3]


def cpu_seconds(who: int) -> float:
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def main() -> None:
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    t_run = sys.argv[2] if len(sys.argv) > 2 else "1000"
    binary = os.environ.get("PRV_BIN", str(ROOT / "target" / "release" / "prv"))
    q, beta = "0.5:12:50", "0.1:15:50"
    cli, py, cli_cpu, py_cpu = [], [], [], []
    for _ in range(rounds):
        with tempfile.TemporaryDirectory() as out:
            cpu = cpu_seconds(resource.RUSAGE_CHILDREN)
            start = time.perf_counter()
            subprocess.run(
                [binary, "--format", "json", "safety-map", "--zeta", "0.39", "--q", q,
                 "--beta", beta, "--t-run", t_run, "--out", out],
                check=True, capture_output=True,
            )
            cli.append(time.perf_counter() - start)
            cli_cpu.append(cpu_seconds(resource.RUSAGE_CHILDREN) - cpu)
        cpu = cpu_seconds(resource.RUSAGE_SELF)
        start = time.perf_counter()
        prv.safety_map(zeta=0.39, q=np.linspace(0.5, 12, 50), beta=np.linspace(0.1, 15, 50),
                       t_run=float(t_run))
        py.append(time.perf_counter() - start)
        py_cpu.append(cpu_seconds(resource.RUSAGE_SELF) - cpu)
        print(f"cli {cli[-1]:.2f} s wall {cli_cpu[-1]:.2f} s CPU, "
              f"python {py[-1]:.2f} s wall {py_cpu[-1]:.2f} s CPU", flush=True)
    med = statistics.median
    print(f"median: cli {med(cli):.2f} s wall {med(cli_cpu):.2f} s CPU, python {med(py):.2f} s "
          f"wall {med(py_cpu):.2f} s CPU; python / cli: wall {med(py) / med(cli):.3f}, "
          f"CPU {med(py_cpu) / med(cli_cpu):.3f}; load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
