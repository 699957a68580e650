"""The quickstart notebook runs headless without error (nbclient), and its code type-checks
with ``mypy --strict`` against the package's types (py.typed, the native module's stubs)."""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys

import nbformat
from nbclient import NotebookClient

NOTEBOOK = pathlib.Path(__file__).resolve().parents[1] / "examples" / "quickstart.ipynb"


def test_the_quickstart_notebook_runs() -> None:
    nb = nbformat.read(NOTEBOOK, as_version=4)  # type: ignore[no-untyped-call]
    os.environ["MPLBACKEND"] = "Agg"
    NotebookClient(nb, timeout=900, kernel_name="python3").execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "bistable ranges: [(" in text  # Fig 6a has its bistable range


def test_the_notebook_code_passes_mypy_strict(tmp_path: pathlib.Path) -> None:
    nb = nbformat.read(NOTEBOOK, as_version=4)  # type: ignore[no-untyped-call]
    script = tmp_path / "quickstart.py"
    script.write_text("\n\n".join(c.source for c in nb.cells if c.cell_type == "code") + "\n")
    done = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-incremental", str(script)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr
