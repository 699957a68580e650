"""Shared helpers: the release ``prv`` binary of this checkout and its JSON."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
from typing import Any, List

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def prv_binary() -> pathlib.Path:
    """``$PRV_BIN``, else the workspace's release build (``cargo build --release``)."""
    return pathlib.Path(os.environ.get("PRV_BIN", ROOT / "target" / "release" / "prv"))


@pytest.fixture(scope="session")
def cli() -> Any:
    """Runs ``prv --format json ARGS`` and parses its standard output."""
    binary = prv_binary()
    if not binary.exists():
        pytest.fail(f"no prv binary at {binary}: run `cargo build --release -p prv-cli` or set PRV_BIN")

    def run(*args: str) -> Any:
        done = subprocess.run(
            [str(binary), "--format", "json", *args], capture_output=True, text=True, check=True
        )
        return json.loads(done.stdout)

    return run


def strings(*values: float) -> List[str]:
    """Numbers as the command line takes them (repr: exact round trip)."""
    return [repr(v) for v in values]
