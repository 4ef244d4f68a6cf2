"""Benchmark: the certifier on the issue 12 cases (issue 16, item 4).

Run:  python benchmarks/certifier.py                 # all three cases
      python benchmarks/certifier.py --cases circle   # one
      python benchmarks/certifier.py --intervals compiled   # one interval layer only

Each case is measured with the numpy interval layer (the baseline), then with its compiled
operations one by one (issue 24, :mod:`preloadcli.core.compiled_intervals`), then with the
fused layer (the box quantities traced once into a tape run by one compiled interpreter,
:mod:`preloadcli.core.tape`), in the same process; each row gives its speed-up over the
baseline (the certification, the certified solve) and whether its verdict is the baseline's.

Cases (targets of issue 12 on this 2-core machine):

- ``circle``: the Table 2 design on the bundled 10 mm circle (``specs/wei-simaan-2010-path.yaml``),
  target 2 s;
- ``disk``: the sampled robust design on the 10 mm disk at one orientation
  (``specs/wei-simaan-2010-disk.yaml`` with ``method: robust``), target 30 s;
- ``disk-5deg``: the same disk over a +-5 deg orientation range (11 samples), target 3 min.

For each: the certification of that design (``certify_design``: boxes, seconds, boxes/s, the
share of the time spent in the interval enclosures) and the certified solve of the spec
(``solve`` with certification: sampled optimum, then certified refinement).

Issue 21's cases under manufacturing tolerances (``python benchmarks/certifier.py --tolerances``),
each the command a user runs, in a fresh process (its own peak memory, by ``getrusage``):

- ``circle-tol``: ``specs/wei-simaan-2010-path.yaml`` with ``method: robust`` and the tolerances
  of :data:`CIRCLE_TOLERANCES`, target 60 s and 1 GiB; then ``check --certify`` of the design as
  printed;
- ``3rrr-tol``: ``specs/3rrr.yaml`` with :data:`RRR_TOLERANCES`, target 120 s and 1 GiB;
- ``init-tol``: the ``preload init`` template with its tolerance block uncommented, target 60 s;
- ``capped``: ``check --certify --time-limit 10 --max-memory 300MB`` of issue 21's large case (the
  3-RRR example on a 20 x 20 mm square, 0.05-0.1 mm on links and points, 10 % on the spring
  rates, 0.5 deg on the assembly angles), over +-5 deg of orientation, with 1.3 times its
  sampled optimum (a design with margin whose proof cannot finish in 10 s; at one orientation
  it now certifies in 3 s): exit 1, undecided, the proven share and the worst box.

For the certified solves: the energy of the certified design beside a lower bound on any design
that survives the tolerances (the sampled optimum over tolerance corners: at every sample, for
each actuator, the corner of the tolerance box its effort's gradient points down to, rows added
until the LP's design meets them all; each row is a real robot at a real pose, so the LP is a
relaxation), and the nominal sampled optimum (the price of the tolerances).
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import json
import os
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from preloadcli.analysis import solve
from preloadcli.analysis.certification import certify_design
from preloadcli.core import intervals, tape
from preloadcli.core.compiled_intervals import FUSED_VARIABLE
from preloadcli.spec import spec_from_dict

ROOT = Path(__file__).resolve().parent.parent
#: Table 2 of the paper [N m].
TABLE_2 = np.array([0.6048, 0.8102, 0.9913])
CASES = ("circle", "disk", "disk-5deg")
TARGETS = {"circle": 2.0, "disk": 30.0, "disk-5deg": 180.0}


def case_spec(case: str) -> dict[str, Any]:
    """The spec of a case, from the bundled specs."""
    name = "wei-simaan-2010-path.yaml" if case == "circle" else "wei-simaan-2010-disk.yaml"
    data = yaml.safe_load((ROOT / "specs" / name).read_text())
    if case != "circle":
        data["method"] = "robust"
    if case == "disk-5deg":
        data = copy.deepcopy(data)
        data["task"]["workspace"]["orientation"] = {"min": "-5 deg", "max": "5 deg", "samples": 11}
        data["task"]["home_pose"] = ["10 mm", "0 mm", "0 deg"]
    return data


#: The operands each arithmetic instruction of a tape reads (``core/tape.py``'s opcodes), those
#: :func:`instruction_mix` looks for a zero in: the interval and float ``+ - * /`` two, the
#: product rule ``da * b + a * db`` four, ``square``, ``sqrt`` and negation one.
OPERANDS = {
    **dict.fromkeys((tape.ADD, tape.SUB, tape.MUL, tape.DIV), 2),
    **dict.fromkeys((tape.FADD, tape.FSUB, tape.FMUL, tape.FDIV), 2),
    tape.PRODUCT_RULE: 4,
    **dict.fromkeys((tape.SQUARE, tape.SQRT, tape.NEG, tape.FSQUARE, tape.FSQRT, tape.FNEG), 1),
}


def instruction_mix(traced: tape.Tape) -> str:
    """A tape's instructions by kind, the commonest first (their shares), and the share of
    the arithmetic ones (:data:`OPERANDS`) with an operand that is the constant 0 (a derivative
    direction a quantity does not depend on, say: what leaving such directions out could save
    at most)."""
    names = {v: k for k, v in vars(tape).items() if k.isupper() and isinstance(v, int)}
    code = np.asarray(traced.code)
    if not len(code):
        return "no instructions"
    zero = {i for i, (lo, hi) in enumerate(traced.constants) if lo == 0.0 and hi == 0.0}
    kinds, counts = np.unique(code[:, 0], return_counts=True)
    order = np.argsort(-counts, kind="stable")
    shares = ", ".join(
        f"{names.get(int(kinds[i]), kinds[i])} {100 * counts[i] / len(code):.0f}%" for i in order
    )
    # the operand columns each instruction reads (an unused one holds register 0, the zero)
    used = np.array([OPERANDS.get(int(op), 0) for op in code[:, 0]])
    columns = np.arange(4)[None, :] < used[:, None]
    with_zero = np.any(columns & np.isin(code[:, 2:6], list(zero)), axis=1)
    return f"{shares}; {100 * np.count_nonzero(with_zero) / len(code):.1f}% with a zero operand"


@contextlib.contextmanager
def tape_timers() -> Iterator[dict[str, Any]]:
    """Time the fused layer's tapes while the block runs: the seconds of ``tape.run`` (the
    compiled interpreter and its numpy set-up), of the compiled interpreter alone, of the
    operations it replays by numpy (``tape._replay``), the instructions run (a tape's length
    times its boxes), the boxes (a box counted once per tape that runs it) and the longest
    tape's :func:`instruction_mix`."""
    figures: dict[str, Any] = {"tape_seconds": 0.0, "replay_seconds": 0.0}
    figures |= {"interpreter_seconds": 0.0, "tape_instructions": 0.0, "tape_boxes": 0.0}
    longest = [-1]
    run, replay = tape.run, tape._replay

    def timed_run(traced: Any, inputs: Any, count: int, interpreter: Any) -> Any:
        def timed_interpreter(code: Any, start: int, stop: int, registers: Any) -> None:
            begin = time.perf_counter()
            try:
                interpreter(code, start, stop, registers)
            finally:
                figures["interpreter_seconds"] += time.perf_counter() - begin

        if len(traced.code) > longest[0]:
            longest[0] = len(traced.code)
            figures["tape_mix"] = instruction_mix(traced)
        begin = time.perf_counter()
        try:
            return run(traced, inputs, count, timed_interpreter)
        finally:
            figures["tape_seconds"] += time.perf_counter() - begin
            figures["tape_instructions"] += float(len(traced.code) * count)
            figures["tape_boxes"] += float(count)

    def timed_replay(call: Any, registers: Any) -> None:
        begin = time.perf_counter()
        try:
            replay(call, registers)
        finally:
            figures["replay_seconds"] += time.perf_counter() - begin

    tape.run, tape._replay = timed_run, timed_replay  # type: ignore[assignment]
    try:
        yield figures
    finally:
        tape.run, tape._replay = run, replay  # type: ignore[assignment]


def bound_line(figures: dict[str, Any]) -> str:
    """Where a certification's time went (what bounds its speed): the certifier's seconds
    split into the enclosures (of which the tapes: their instructions, the compiled
    interpreter's seconds with the nanoseconds an instruction takes a box, the operations
    replayed by numpy, and the rest: the registers filled and read) and the branch and bound
    around them, and the set-up before the first box; then the longest tape's instructions."""
    total = figures["seconds"]
    certifier = figures["certifier_seconds"]
    enclosure = figures["enclosure_seconds"]
    taped = figures.get("tape_seconds", 0.0)
    replayed = figures.get("replay_seconds", 0.0)
    interpreted = figures.get("interpreter_seconds", 0.0)
    count = figures.get("tape_instructions", 0.0)

    def part(seconds: float) -> str:
        return f"{seconds:.2f} s ({100 * seconds / total:.0f}%)" if total else "0"

    text = (
        f"of {total:.2f} s: set-up {part(total - certifier)}, branch and bound "
        f"{part(certifier - enclosure)}, enclosures {part(enclosure)}"
    )
    if taped and count and figures.get("tape_boxes"):  # a tape ran instructions over boxes
        per_box = count / figures["tape_boxes"]
        text += (
            f"; of these, tapes {part(taped)}: {count:.3g} instructions ({per_box:.0f} a box "
            f"a tape runs), the compiled interpreter {part(interpreted)} "
            f"({1e9 * interpreted / count:.1f} ns an instruction a box), numpy-replayed "
            f"operations {part(replayed)}, registers filled and read "
            f"{part(taped - interpreted - replayed)}"
        )
        if figures.get("tape_mix"):
            text += f"; the longest tape's instructions: {figures['tape_mix']}"
    return text


def measure(case: str, layer: str | None = None) -> dict[str, float]:
    """Certify the case's design, then run its certified solve: figures of both.

    ``layer`` forces the interval layer's implementation (``numpy`` or ``compiled``,
    :func:`preloadcli.core.intervals.use`) from the start, ``compiled`` with its operations one
    by one (``PRELOADCLI_FUSED=never``), ``fused`` the compiled layer with each problem's box
    quantities traced into a compiled tape once it has enclosed 2000 boxes
    (:mod:`preloadcli.core.tape`, ``PRELOADCLI_FUSED=auto``); None leaves it to
    ``PRELOADCLI_INTERVALS`` (default ``auto``: compiled once the enclosures took 1 s).
    """
    os.environ[FUSED_VARIABLE] = "never" if layer in ("numpy", "compiled") else "auto"
    intervals.use("compiled" if layer == "fused" else layer)
    loaded = spec_from_dict(case_spec(case), base_dir=ROOT / "specs")
    if case == "circle":
        preloads = TABLE_2
        home = np.array([0.01, 0.0, 0.0])
    else:
        sampled = solve(loaded, certify=False)
        preloads = np.asarray(sampled.preloads, dtype=np.float64)
        home = np.asarray(sampled.home_pose, dtype=np.float64)
    start = time.perf_counter()
    with tape_timers() as timers:
        result = certify_design(loaded, preloads, home)
    wall = time.perf_counter() - start
    certificate = result.certificate
    start = time.perf_counter()
    solved = solve(loaded, certify=True)
    solve_seconds = time.perf_counter() - start
    solved_certificate = None if solved.certification is None else solved.certification.certificate
    return {
        "intervals": layer or intervals.implementation(),  # type: ignore[dict-item]
        "status": certificate.status,  # type: ignore[dict-item]
        "lower_bound": [float(v) for v in certificate.lower_bound],  # type: ignore[dict-item]
        "boxes": certificate.boxes,
        "seconds": wall,
        "certifier_seconds": certificate.seconds,
        "enclosure_seconds": certificate.enclosure_seconds,
        **timers,
        "solve_seconds": solve_seconds,
        "solve_status": "" if solved_certificate is None else solved_certificate.status,  # type: ignore[dict-item]
        "solve_boxes": 0 if solved_certificate is None else solved_certificate.boxes,
    }


#: Issue 21's tolerances on the paper's robot.
CIRCLE_TOLERANCES = {
    "robot": {"base_radius": "0.1 mm", "platform_radius": "0.05 mm", "leg_length": "0.05 mm"},
    "springs": {"stiffness": "5 %", "assembly_angle": "0.2 deg"},
}
#: Issue 21's tolerances on specs/3rrr.yaml.
RRR_TOLERANCES = {
    "robot": {"proximal": "0.05 mm", "distal": "0.05 mm", "base": "0.05 mm", "anchor": "0.05 mm"},
    "springs": {"stiffness": "5 %"},
}
TOLERANCE_CASES = ("circle-tol", "3rrr-tol", "init-tol", "capped")
TOLERANCE_TARGETS = {"circle-tol": 60.0, "3rrr-tol": 120.0, "init-tol": 60.0, "capped": 10.0}


def tolerance_spec(case: str) -> dict[str, Any]:
    """The spec of a tolerance case (module docstring)."""
    if case == "circle-tol":
        data = yaml.safe_load((ROOT / "specs" / "wei-simaan-2010-path.yaml").read_text())
        data["method"] = "robust"
        data["tolerances"] = copy.deepcopy(CIRCLE_TOLERANCES)
        return data
    if case == "capped":  # issue 21's large case, with a design of margin
        data = yaml.safe_load((ROOT / "specs" / "3rrr.yaml").read_text())
        square = {"min": ["-10 mm", "-10 mm"], "max": ["10 mm", "10 mm"]}
        orientation = {"min": "-5 deg", "max": "5 deg", "samples": 5}
        data["task"] = {"workspace": {"rectangle": square, "orientation": orientation}}
        data["task"]["workspace"]["resolution"] = "1 mm"
        data["tolerances"] = {
            "robot": {"proximal": "0.05 mm", "distal": "0.05 mm", "base": "0.1 mm"},
            "springs": {"stiffness": "10 %", "assembly_angle": "0.5 deg"},
        }
        data["tolerances"]["robot"]["anchor"] = "0.05 mm"
        sampled = solve(spec_from_dict(copy.deepcopy(data)), certify=False)
        data["design"] = {"preloads": [f"{1.3 * v:.6f} N*m" for v in sampled.preloads]}
        return data
    if case == "3rrr-tol":
        data = yaml.safe_load((ROOT / "specs" / "3rrr.yaml").read_text())
        data["tolerances"] = copy.deepcopy(RRR_TOLERANCES)
        return data
    from importlib.resources import files

    text = files("preloadcli.templates").joinpath("spec.yaml").read_text(encoding="utf-8")
    out, inside = [], False
    for line in text.split("\n"):  # uncomment the tolerance block's keys (not its comments)
        inside = line.startswith("# tolerances:") or (inside and line.strip() != "")
        comment = line.startswith(("#   #", "#     #", "#      "))
        out.append(line[2:] if inside and line.startswith("# ") and not comment else line)
    return yaml.safe_load("\n".join(out))


def corner_bound(loaded: Any, home: np.ndarray, start: np.ndarray) -> float:
    """The least energy of any design that survives the tolerances, from below: the sampled
    optimum over tolerance corners (module docstring) [J]."""
    from preloadcli.analysis.certification import certification_problem
    from preloadcli.core import numeric
    from preloadcli.core.box_quantities import quantities
    from preloadcli.core.boxes import initial_boxes, with_references
    from preloadcli.solvers.certified import InfeasibleRows, row_solver
    from preloadcli.solvers.robust import energy

    setup = certification_problem(loaded, home)
    problem = setup.problem
    t = problem.tolerances.count
    stiffness = problem.stiffness
    solve_rows = row_solver("energy", stiffness)
    rows_a: list[np.ndarray] = []
    rows_b: list[np.ndarray] = []

    starts = [
        with_references(problem, initial_boxes(problem, g), setup.references)
        for g in range(len(problem.pieces))
    ]

    def terms(group: int, deltas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per initial box of the group (at its centre: a pose of the task), the efforts
        ``f_i = B_i - A_i . z``: A (P, R, 3), B (P, R)."""
        pieces = problem.pieces[group]
        boxes = starts[group]
        d = pieces.dimensions
        count = len(boxes)
        centre = 0.5 * (boxes.lo + boxes.hi)
        params = tuple([centre[:, j] for j in range(d)] + [deltas[:, j] for j in range(t)])
        rows = pieces.table[boxes.piece]
        with np.errstate(all="ignore"):
            q = quantities(
                numeric, problem, pieces, rows, boxes.near, np.zeros((count, 3)), params, True
            )
        offsets = [q["offsets"]] + [
            q["case_offsets"][c * 3 : c * 3 + 3] for c in range(len(problem.cases))
        ]
        b = np.stack([np.broadcast_to(v, (count,)) for o in offsets for v in o], -1)
        a = np.stack(
            [
                np.stack(
                    [np.broadcast_to(q["coefficients"][i * 3 + k], (count,)) for k in range(3)], -1
                )
                for _ in offsets
                for i in range(3)
            ],
            1,
        )
        return a, b

    z = np.asarray(start, dtype=np.float64) / stiffness
    for _ in range(6):
        added = 0
        for group in range(len(problem.pieces)):
            count = len(starts[group])
            base_a, base_b = terms(group, np.zeros((count, t)))
            gradient = np.zeros((count, base_b.shape[1], t))
            for j in range(t):  # the effort's slope along each tolerance, by differences
                step = np.zeros((count, t))
                step[:, j] = 1e-6
                a, b = terms(group, step)
                gradient[:, :, j] = ((b - a @ z) - (base_b - base_a @ z)) / 1e-6
            for r in range(base_b.shape[1]):
                corner = -np.sign(gradient[:, r, :])
                a, b = terms(group, corner)
                slack = b[:, r] - a[:, r] @ z - problem.threshold
                rows_a.append(a[:, r] / stiffness)
                rows_b.append(b[:, r] - problem.threshold)
                added += int(np.count_nonzero(slack < -1e-9))
        a_all, b_all = np.concatenate(rows_a), np.concatenate(rows_b)
        finite = np.isfinite(b_all) & np.all(np.isfinite(a_all), axis=-1)
        try:
            preloads = solve_rows(a_all[finite], b_all[finite], -10 * np.ones(3), 10 * np.ones(3))
        except InfeasibleRows:
            return float("nan")
        z = preloads / stiffness
        if added == 0:
            break
    return float(energy(preloads, stiffness))


def measure_tolerances(case: str) -> dict[str, Any]:
    """Run a tolerance case as a user would (the CLI), its figures."""
    import subprocess
    import sys
    import tempfile

    data = tolerance_spec(case)
    with tempfile.TemporaryDirectory() as folder:
        spec = Path(folder) / "spec.yaml"
        spec.write_text(yaml.safe_dump(data))
        report = Path(folder) / "report.json"
        command = ["/usr/bin/time", "-f", "peak_kb=%M", sys.executable, "-m", "preloadcli"]
        if case == "capped":
            command += ["check", str(spec), "--certify", "--time-limit", "10"]
            command += ["--max-memory", "300MB"]
        else:
            command += ["solve", str(spec)]
        start = time.perf_counter()
        done = subprocess.run([*command, "-o", str(report)], capture_output=True, text=True)
        seconds = time.perf_counter() - start
        peaks = [line for line in done.stderr.splitlines() if line.startswith("peak_kb=")]
        peak = float(peaks[-1].removeprefix("peak_kb=")) / 1024 if peaks else float("nan")
        document = json.loads(report.read_text()) if report.exists() else {}
        certificate = document.get("certificate") or {}
        out: dict[str, Any] = {
            "case": case,
            "exit": done.returncode,
            "status": certificate.get("status", ""),
            "boxes": certificate.get("boxes", 0),
            "seconds": seconds,
            "peak_mb": peak,
            "proven_share": certificate.get("proven_share"),
            "traceback": "Traceback" in done.stderr,
            "worst_box": certificate.get("worst_box"),
            "stderr": done.stderr.strip().splitlines()[-4:],
        }
        if case == "capped" or not document:
            return out
        preloads = np.asarray(document["preloads"])
        home = np.asarray(document["home_pose"])
        check = subprocess.run(
            [
                sys.executable,
                "-m",
                "preloadcli",
                "check",
                str(spec),
                "--certify",
                "--preloads",
                ",".join(repr(float(v)) for v in preloads),
            ],
            capture_output=True,
            text=True,
        )
        out["check_certify_exit"] = check.returncode
        loaded = spec_from_dict(data, base_dir=ROOT / "specs")
        nominal_data = copy.deepcopy(data)
        nominal_data.pop("tolerances")
        nominal = solve(spec_from_dict(nominal_data, base_dir=ROOT / "specs"), certify=False)
        k = np.asarray(loaded.spec.springs.stiffness, dtype=np.float64)
        energy_of = lambda t: float(np.sum(np.asarray(t) ** 2 / (2 * k)))  # noqa: E731
        out["energy"] = energy_of(preloads)
        out["nominal_energy"] = energy_of(nominal.preloads)
        out["largest_preload"] = float(np.max(np.abs(preloads)))
        out["nominal_largest_preload"] = float(np.max(np.abs(nominal.preloads)))
        out["corner_energy"] = corner_bound(loaded, home, nominal.preloads)
        out["over_corner_bound"] = out["energy"] / out["corner_energy"] - 1.0
        return out


def row(case: str, figures: dict[str, Any], baseline: dict[str, Any] | None = None) -> str:
    """One line of the table; with ``baseline`` (the numpy layer's figures of the same case),
    the speed-ups of the certification and of the certified solve over it."""
    rate = figures["boxes"] / figures["certifier_seconds"] if figures["certifier_seconds"] else 0
    share = figures["enclosure_seconds"] / figures["certifier_seconds"]
    text = (
        f"{case:<10}{figures.get('intervals', ''):>9}{figures['status']:>11}{figures['boxes']:>9}"
        f"{figures['seconds']:>9.2f}{TARGETS[case]:>8.0f}{rate:>10.0f}{100 * share:>8.0f}%"
        f"{figures['solve_seconds']:>9.2f}{figures['solve_status']:>11}{figures['solve_boxes']:>9}"
    )
    if baseline is not None:
        text += f"{baseline['seconds'] / figures['seconds']:>8.2f}x"
        text += f"{baseline['solve_seconds'] / figures['solve_seconds']:>8.2f}x"
        same = all(figures[k] == baseline[k] for k in ("status", "boxes", "lower_bound"))
        text += f"{'same' if same else 'differs':>9}"
    return text


HEADER = (
    f"{'case':<10}{'layer':>9}{'status':>11}{'boxes':>9}{'seconds':>9}{'target':>8}"
    f"{'boxes/s':>10}{'interval':>9}{'solve s':>9}{'solve':>11}{'boxes':>9}"
    f"{'speedup':>9}{'solve x':>9}{'verdict':>9}"
)
#: The interval layers a case is measured with (``--intervals``): the numpy layer (the
#: baseline), the compiled operations one by one, and the fused tapes. ``verdict``: the
#: certificate's status, box count and lower bounds the same as the baseline's (a refutation's
#: box count may differ: the certifier's tightening of a refuted bound is time-limited).
LAYERS = ("numpy", "compiled", "fused")


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--cases", nargs="+", choices=CASES, default=list(CASES))
    parser.add_argument("--json", action="store_true", help="one JSON line per case")
    parser.add_argument(
        "--intervals",
        nargs="+",
        choices=("numpy", "compiled", "fused", "auto"),
        default=list(LAYERS),
        help="interval layers to measure each case with (default: numpy, compiled, fused)",
    )
    parser.add_argument(
        "--tolerances", nargs="*", choices=TOLERANCE_CASES, help="issue 21's tolerance cases"
    )
    args = parser.parse_args()
    if args.tolerances is not None:
        for case in args.tolerances or TOLERANCE_CASES:
            print(json.dumps(measure_tolerances(case)), flush=True)
        return
    if not args.json:
        print(HEADER)
    for case in args.cases:
        baseline = None
        for layer in args.intervals:
            figures = measure(case, layer)
            if args.json:
                print(json.dumps({"case": case, **figures}), flush=True)
            else:
                print(row(case, figures, baseline if layer != "numpy" else None), flush=True)
                print(f"  {bound_line(figures)}", flush=True)
            if layer == "numpy":
                baseline = figures


if __name__ == "__main__":
    main()
