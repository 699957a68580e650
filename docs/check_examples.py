#!/usr/bin/env python3
"""Runs every example command of the documentation as written.

Every line that starts with `prv ` inside a fenced code block of docs/commands.md (or of the
Markdown files given as arguments, relative to the repository root) is run with the release
binary `target/release/prv` (build it first: `cargo build --release -p prv-cli`), from a fresh
scratch folder that links the repository's `examples/`. A command passes when it exits with 0 and
prints something. Prints one line per command and exits non-zero if any failed.

    python3 docs/check_examples.py [FILE.md ...]
"""
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(ROOT, "target", "release", "prv")


def example_commands(markdown):
    """The `prv …` lines of the fenced code blocks of one Markdown file."""
    fenced = False
    with open(os.path.join(ROOT, markdown), encoding="utf-8") as f:
        for line in f:
            if line.startswith("```"):
                fenced = not fenced
            elif fenced and line.startswith("prv "):
                yield line.strip()


def main(files):
    if not os.path.exists(BINARY):
        sys.exit(f"{BINARY} is missing: run `cargo build --release -p prv-cli` first")
    failed = 0
    total = 0
    with tempfile.TemporaryDirectory(prefix="prv-doc-examples-") as scratch:
        os.symlink(os.path.join(ROOT, "examples"), os.path.join(scratch, "examples"))
        for markdown in files:
            for command in example_commands(markdown):
                total += 1
                start = time.time()
                run = subprocess.run(
                    BINARY + command[len("prv"):],
                    shell=True,
                    cwd=scratch,
                    capture_output=True,
                    text=True,
                )
                ok = run.returncode == 0 and run.stdout.strip() != ""
                failed += not ok
                status = "ok  " if ok else "FAIL"
                print(f"{status} {time.time() - start:6.1f} s  [{markdown}] {command}", flush=True)
                if not ok:
                    print(f"     exit {run.returncode}: {run.stderr.strip()[:500]}", flush=True)
    print(f"{total} commands, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:] or ["docs/commands.md"]))
