"""benchmarks/intervals.py runs at a tiny size (never timed here): its tables cannot rot."""

from __future__ import annotations

import os
import subprocess
import sys

from tests.conftest import ROOT


def test_interval_benchmark_prints_both_tables() -> None:
    done = subprocess.run(
        [sys.executable, "benchmarks/intervals.py", "--sizes", "50", "--per-box", "5", "--quick"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
        timeout=300,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].split()[:2] == ["what", "N"]
    for label in ("ours, natural, k=1", "ours, centred, k=3", "python-flint arb, natural, k=3"):
        assert any(line.startswith(label) for line in lines), label
    assert any(line.startswith("mean width of the enclosure of q") for line in lines)
