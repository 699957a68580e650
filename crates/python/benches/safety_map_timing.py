"""The 50 × 50 emergency-opening map from Python and from the CLI, interleaved, wall time each
(BENCHMARKS.md). Usage: python benches/safety_map_timing.py [ROUNDS] [T_RUN]; the CLI is
$PRV_BIN or the workspace's target/release/prv."""

from __future__ import annotations

import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import prv

ROOT = pathlib.Path(__file__).resolve().parents[3]


def main() -> None:
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    t_run = sys.argv[2] if len(sys.argv) > 2 else "1000"
    binary = os.environ.get("PRV_BIN", str(ROOT / "target" / "release" / "prv"))
    q, beta = "0.5:12:50", "0.1:15:50"
    cli, py = [], []
    for _ in range(rounds):
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            subprocess.run(
                [binary, "--format", "json", "safety-map", "--zeta", "0.39", "--q", q,
                 "--beta", beta, "--t-run", t_run, "--out", out],
                check=True, capture_output=True,
            )
            cli.append(time.perf_counter() - start)
        start = time.perf_counter()
        prv.safety_map(zeta=0.39, q=np.linspace(0.5, 12, 50), beta=np.linspace(0.1, 15, 50),
                       t_run=float(t_run))
        py.append(time.perf_counter() - start)
        print(f"cli {cli[-1]:.2f} s, python {py[-1]:.2f} s", flush=True)
    print(f"median: cli {statistics.median(cli):.2f} s, python {statistics.median(py):.2f} s, "
          f"ratio {statistics.median(py) / statistics.median(cli):.3f}")


if __name__ == "__main__":
    main()
