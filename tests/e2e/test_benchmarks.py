"""The benchmarks run (at tiny sizes) so that they cannot rot; they are never timed here."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from tests.conftest import ROOT


def _run(*args: str) -> str:
    done = subprocess.run(
        [sys.executable, *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
        timeout=300,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


#: Each group of benchmarks/run.py's rows (run apart, so that the suite's workers share them)
#: and the labels its lines start with.
RUN_ROWS = {
    "kernels": (
        "check kernel, numpy",
        "check kernel, numba",
        "numba start-up (cache)",
        "break-even of the start-up",
        "whole check, auto kernel",
    ),
    "commands": (
        "preload check, markdown",
        "preload check, json",
        "  stages of the check",
        "  kernel (check_kernel)",
        "  crossing test (check_crossings)",
        "  imports (fresh process)",
    ),
    "solves": ("robust solve, sampled", "paper method", "  output writing", "grid generation"),
    "certifier": (
        "certify circle (certified) numpy",
        "certify circle (certified) compiled",
        "certify circle (certified) fused",
        "  numpy: of ",
        "  fused: of ",
        "certified solve circle numpy",
        "certified solve circle compiled",
        "certified solve circle fused",
    ),
    "startup": (
        "start-up: preload --help",
        "start-up: preload solve path",
        "  solve start-up: certifier",
    ),
}


@pytest.mark.parametrize("rows", sorted(RUN_ROWS))
def test_benchmark_suite_prints_its_table(rows: str) -> None:
    out = _run(
        "benchmarks/run.py",
        *("--rows", rows, "--quick", "--sizes", "2000", "--reference-poses", "30"),
        *("--robust-poses", "2000", "--paper-poses", "500", "--grid-poses", "2000"),
        *("--certify", "circle", "--tolerances"),
    )
    lines = out.splitlines()
    assert lines[0].split()[:4] == ["figure", "N", "seconds", "value"]
    for label in RUN_ROWS[rows]:
        assert any(line.startswith(label) for line in lines), label
    others = {label for group, labels in RUN_ROWS.items() if group != rows for label in labels}
    assert not [line for line in lines if line.startswith(tuple(others))], "another group's row"
    assert lines[-1].startswith("machine: ")
    if rows == "certifier":
        bounds = [line for line in lines if line.startswith("  numpy: of ")]
        assert "branch and bound" in bounds[0] and "enclosures" in bounds[0], bounds


def test_certifier_benchmark_says_where_a_fused_run_spends_its_time() -> None:
    """A fused run's tapes: their instructions, the compiled interpreter's seconds and the
    nanoseconds an instruction takes, the numpy replays, the rest, and the longest tape's mix."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import certifier

    from preloadcli.core import compiled_intervals, tape
    from preloadcli.core.intervals import Interval, product_rule

    recorder = tape.Recorder()
    x = recorder.input((), False)
    traced = tape.finish(recorder, x * x + x * 0.0 + tape.SPACE.sin(x))
    box = Interval(np.linspace(0.0, 1.0, 5), np.linspace(0.5, 1.5, 5))
    run, replay = tape.run, tape._replay
    with certifier.tape_timers() as timers:
        if compiled_intervals.supported():
            tape.run(traced, [box], 5, compiled_intervals.load_tape())
    if compiled_intervals.supported():
        assert timers["tape_boxes"] == 5 and timers["tape_instructions"] == 5 * len(traced.code)
        assert timers["tape_seconds"] >= timers["interpreter_seconds"] + timers["replay_seconds"]
        assert timers["interpreter_seconds"] > 0.0 and timers["replay_seconds"] >= 0.0
        assert timers["tape_mix"] == certifier.instruction_mix(traced)
    assert (tape.run, tape._replay) == (run, replay)  # restored
    kinds = {int(op) for op in traced.code[:, 0]}
    assert tape.MUL in kinds and tape.ADD in kinds  # x * x, x * 0 and the sum
    mix = certifier.instruction_mix(traced)
    with_zero = f"{100 / len(traced.code):.1f}% with a zero operand"  # x * 0 alone
    assert mix.endswith(with_zero) and "MUL " in mix and "ADD " in mix, mix
    recorder = tape.Recorder()
    x, y = recorder.input((1,), False), recorder.input((), False)
    rule = tape.finish(recorder, product_rule(x, y, y, np.zeros((1, 1))))  # da b + a 0
    assert [int(op) for op in rule.code[:, 0]] == [tape.PRODUCT_RULE]
    assert certifier.instruction_mix(rule) == "PRODUCT_RULE 100%; 100.0% with a zero operand"
    figures = {"seconds": 2.0, "certifier_seconds": 1.5, "enclosure_seconds": 1.0, "boxes": 10}
    figures |= {"tape_seconds": 0.5, "replay_seconds": 0.1, "tape_instructions": 4e6}
    figures |= {"tape_boxes": 2000.0, "interpreter_seconds": 0.3, "tape_mix": "MUL 60%"}
    text = certifier.bound_line(figures)
    assert text.startswith("of 2.00 s: set-up 0.50 s (25%), branch and bound 0.50 s (25%), ")
    assert "tapes 0.50 s (25%): 4e+06 instructions (2000 a box a tape runs)" in text
    assert "the compiled interpreter 0.30 s (15%) (75.0 ns an instruction a box)" in text
    assert "numpy-replayed operations 0.10 s (5%), registers filled and read 0.10 s (5%)" in text
    assert text.endswith("; the longest tape's instructions: MUL 60%")
    figures["tape_seconds"] = 0.0  # the numpy or compiled layer: no tape ran
    assert "tapes" not in certifier.bound_line(figures)


def test_whole_check_benchmark_prints_its_figures_and_stages() -> None:
    out = _run("benchmarks/whole_check.py", "--poses", "2000", "--repeat", "1", "--stages")
    assert "whole check" in out and "peak" in out
    for stage in ("imports (fresh process)", "kernel (check_kernel)", "crossing test"):
        assert stage in out, stage


def test_check_grid_and_robust_benchmarks_run() -> None:
    assert "poses/s" in _run("benchmarks/check_grid.py", "--side", "30", "--repeat", "1")
    assert "robust" in _run("benchmarks/robust_solve.py", "--poses", "500", "--repeat", "1")


def test_interval_benchmark_prints_both_tables() -> None:
    out = _run("benchmarks/intervals.py", "--sizes", "50", "--per-box", "5", "--quick")
    lines = out.splitlines()
    assert lines[0].split()[:2] == ["what", "N"]
    for label in ("ours, natural, k=1", "ours, centred, k=3", "python-flint arb, natural, k=3"):
        assert any(line.startswith(label) for line in lines), label
    assert any(line.startswith("mean width of the enclosure of q") for line in lines)


def test_output_benchmark_prints_both_tables() -> None:
    out = _run("benchmarks/outputs.py", "--rows", "2000", "--grid", "2000", "--repeat", "1")
    assert "speed-up of the CSV writer" in out and "after B/pose" in out


def test_sweep_benchmark_prints_its_table() -> None:
    out = _run("benchmarks/sweep.py", "--lengths", "2", "--rates", "2", "--no-dask")
    lines = out.splitlines()
    assert "results equal: True" in lines[0]
    assert lines[1].split()[:2] == ["executor", "seconds"]
    assert [line.split(",")[0] for line in lines[2:]] == ["local", "local"]


def test_startup_benchmark_names_every_stage() -> None:
    """``preload solve`` start to end and its stages, each with a share (issue 24)."""
    out = _run("benchmarks/startup.py", "--runs", "1")
    lines = out.splitlines()
    assert lines[1].startswith("whole command, 1 runs: wall best ")
    for stage in ("numpy", "pydantic", "spec models", "spec load", "solve", "certifier", "report"):
        assert any(line.split("  ")[0] == stage and line.endswith("%") for line in lines), stage
    assert lines[-1].startswith("machine: ")


def test_suite_benchmark_reports_the_counts_of_its_run() -> None:
    """benchmarks/suite.py on one small test file (the whole suite is benchmarks/run.py's row)."""
    out = _run("benchmarks/suite.py", "--", "-n0", "tests/test_sizes.py")
    lines = out.splitlines()
    assert lines[0].startswith("whole test suite: ") and lines[0].endswith("exit 0"), lines
    assert lines[1].startswith("summary: ") and " passed" in lines[1], lines
    assert lines[-1].startswith("machine: ")


def test_certify_campaign_gives_every_nth_case_tolerances() -> None:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import certify_campaign

    def chosen(every: int) -> list[int]:
        return [seed for seed in range(7) if certify_campaign.toleranced(seed, every)]

    assert chosen(0) == [] and chosen(1) == list(range(7))  # --tolerances-every 1 gave none
    assert chosen(2) == [1, 3, 5] and chosen(3) == [1, 4]


def test_certify_campaign_runs_without_a_clock() -> None:
    """``--time-limit inf --max-boxes N``: every stage ends on boxes only (seed 1: two
    certified designs of a few dozen boxes each, within the budget)."""
    args = ("--cases", "1", "--start", "1", "--figures", "--time-limit", "inf")
    out = _run("benchmarks/certify_campaign.py", *args, "--max-boxes", "2000")
    lines = out.splitlines()
    assert "budget: 2000 boxes, time limit inf s" in lines and "problems: 0" in lines, out
    assert "(tolerances)" not in out  # none asked for (--tolerances-every 0)
    boxes = [int(line.rsplit(" boxes ", 1)[1]) for line in lines if " boxes " in line]
    assert len(boxes) == 2 and all(0 < count <= 2000 for count in boxes), out
