"""Compare `preload check` reports with and without the [fast] extra, or of two trees (issue 24:
"identical reports with and without [fast]"; a streamed grid changes no report).

Run:  python benchmarks/compare_reports.py                 # this tree, with and without numba
      python benchmarks/compare_reports.py --quick         # without the 1e7-pose check
      python benchmarks/compare_reports.py --other /work/main/.venv/bin/preload   # two trees

Each case runs in a fresh folder per side (the same relative output names, so that "wrote
FILE" lines agree) and compares stdout, stderr, the exit code and every file written. Without
``--other`` the two sides are this tree's ``preload`` with numba and without it
(``sys.modules["numba"] = None`` in a ``sitecustomize`` on ``PYTHONPATH``: the numpy kernel
and the numpy interval layer); with it, the two trees, each with numba, and some cases again
both without. ``--other`` must keep the ``PYTHONPATH`` it is given (a venv's ``preload``, not a
wrapper that sets its own: its "without numba" would run with numba). Cases:
every bundled spec (``check SPEC``, and ``--format json``); the paper's disk of
``benchmarks/whole_check.py`` at 1e7 poses (markdown), 3.1e6 (JSON), 1.2e6 (JSON with a
``--map`` CSV) and with a failing design; a rectangle and a polygon workspace, a range of
orientations, a 3-RPR disk and a five-bar's disk (a robot without orientation), all beyond
``PER_POSE_LIMIT`` poses so that the grid is streamed. Prints one line per case and exits 1
if any differs.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from whole_check import PRELOADS, whole_spec  # noqa: E402

#: The certifier's wall time on stderr and the share of it in enclosures, the one thing two
#: runs need not share.
TIMING = re.compile(rb"in [0-9.]+ s \([0-9.e+]+ boxes/s, [0-9]+ %")
NO_NUMBA = 'import sys\nsys.modules["numba"] = None  # find_spec("numba") is None: no [fast]\n'


def resolution_for(area: float, poses: float) -> str:
    """The resolution [mm] that gives about ``poses`` grid points over ``area`` [m^2]."""
    return f"{math.sqrt(area / poses) * 1e3!r} mm"


def derived_specs() -> dict[str, tuple[dict[str, Any], list[str]]]:
    """The big streamed cases: a spec and the options of its check."""
    base = ["--preloads", PRELOADS, "--no-certify"]
    cases: dict[str, tuple[dict[str, Any], list[str]]] = {}
    rectangle = whole_spec(1_500_000)
    rectangle["task"]["workspace"].pop("disk")
    rectangle["task"]["workspace"]["rectangle"] = {
        "min": ["-8 mm", "-6 mm"],
        "max": ["8 mm", "7 mm"],
    }
    rectangle["task"]["workspace"]["resolution"] = resolution_for(16e-3 * 13e-3, 1.5e6)
    cases["rectangle 1.5e6"] = (rectangle, [*base, "--format", "json"])
    polygon = whole_spec(1_500_000)
    polygon["task"]["workspace"].pop("disk")
    vertices = [
        ["-9 mm", "-8 mm"],
        ["9 mm", "-6 mm"],
        ["2 mm", "0 mm"],
        ["8 mm", "9 mm"],
        ["-7 mm", "7 mm"],
    ]
    polygon["task"]["workspace"]["polygon"] = {"vertices": vertices}
    polygon["task"]["workspace"]["resolution"] = resolution_for(1.6e-4, 1.5e6)
    polygon["analysis"] = {"max_poses": 10_000_000}  # its bounding box's grid is checked
    cases["polygon 1.5e6"] = (polygon, [*base, "--format", "json"])
    turned = whole_spec(200_000)
    turned["task"]["workspace"]["orientation"] = {"min": "-5 deg", "max": "5 deg", "samples": 11}
    turned["analysis"] = {"max_poses": 10_000_000}
    cases["orientations 11 x 2e5"] = (turned, [*base, "--format", "json"])
    cases["orientations 11 x 2e5, markdown"] = (turned, [*base, "--format", "markdown"])
    cases["failing design 3.1e6"] = (
        whole_spec(3_100_000),
        ["--preloads", "0.1,0.1,0.1", "--no-certify", "--format", "json"],
    )
    cases["failing design 3.1e6, markdown"] = (
        whole_spec(3_100_000),
        ["--preloads", "0.1,0.1,0.1", "--no-certify", "--format", "markdown"],
    )
    cases["3.1e6 json"] = (whole_spec(3_100_000), [*base, "--format", "json"])
    cases["1.2e6 json --map"] = (
        whole_spec(1_200_000),
        [*base, "--format", "json", "--map", "map.csv"],
    )
    rpr = yaml.safe_load((ROOT / "specs" / "3rpr.yaml").read_text())
    rpr["task"]["workspace"]["resolution"] = resolution_for(math.pi * 0.02**2, 1.4e6)
    rpr["analysis"] = {"max_poses": 10_000_000}
    cases["3-RPR disk 1.4e6"] = (
        rpr,
        ["--preloads", "0.5,0.5,0.5", "--no-certify", "--format", "json"],
    )
    five = yaml.safe_load((ROOT / "specs" / "five-bar.yaml").read_text())
    five["task"] = {
        "workspace": {
            "disk": {"center": ["0 mm", "130 mm"], "radius": "15 mm"},
            "resolution": resolution_for(math.pi * 0.015**2, 1.3e6),
            "orientation": "0 deg",
            "boundary_samples": 200,
        }
    }
    five["analysis"] = {"max_poses": 10_000_000}
    cases["five-bar disk 1.3e6"] = (
        five,
        ["--preloads", "0.3,0.3", "--no-certify", "--format", "json"],
    )
    return cases


def solved(preload: str, spec: Path, folder: Path, env: dict[str, str]) -> list[str]:
    """``--preloads REPORT`` of the first side's ``solve`` of a spec without a design's preloads
    (none where it has them, or where no design was found)."""
    design = yaml.safe_load(spec.read_text()).get("design") or {}
    if "preloads" in design or "assembly_angles" in design:  # a part alone is no design
        return []
    folder.mkdir(exist_ok=True)
    report = folder / f"{spec.stem}.json"
    arguments = [preload, "solve", str(spec), "--format", "json", "--output", str(report)]
    done = subprocess.run(arguments, capture_output=True, env=env, check=False, timeout=1800)
    return ["--preloads", str(report)] if done.returncode == 0 and report.exists() else []


def run(
    preload: str, folder: Path, spec: Path, options: list[str], env: dict[str, str]
) -> tuple[Any, ...]:
    """stdout, stderr, exit code and the files written of one check in ``folder``."""
    folder.mkdir(parents=True)
    out = (
        "report.json"
        if "json" in options
        else "report.md"
        if "markdown" in options
        else "report.txt"
    )
    arguments = [preload, "check", str(spec), *options, "--output", out]
    done = subprocess.run(
        arguments, cwd=folder, capture_output=True, env=env, check=False, timeout=1800
    )
    files = {p.name: p.read_bytes() for p in sorted(folder.iterdir())}
    stderr = TIMING.sub(b"in T s (R boxes/s, P %", done.stderr)  # the certifier's seconds
    return done.stdout, stderr, done.returncode, files


#: One side of a comparison: a ``preload`` executable and its environment.
Side = tuple[str, dict[str, str]]


def compare(name: str, spec: Path, options: list[str], sides: list[Side], work: Path) -> bool:
    """Run the case on both sides; print and return whether everything agrees."""
    folder = work / name.replace(" ", "_").replace("/", "_")
    results = [
        run(preload, folder / str(i), spec, options, env) for i, (preload, env) in enumerate(sides)
    ]
    (out_a, err_a, code_a, files_a), (out_b, err_b, code_b, files_b) = results
    differ = [
        what
        for what, a, b in (
            ("stdout", out_a, out_b),
            ("stderr", err_a, err_b),
            ("exit code", code_a, code_b),
            ("files", files_a, files_b),
        )
        if a != b
    ]
    sizes = ", ".join(f"{k} {len(v)} B" for k, v in files_a.items())
    print(
        f"{'DIFFERS (' + ', '.join(differ) + ')' if differ else 'SAME'}: {name} "
        f"(exit {code_a}; {sizes})",
        flush=True,
    )
    return not differ


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--other",
        help="the other tree's preload executable (default: none, "
        "this tree with and without numba)",
    )
    parser.add_argument("--preload", default=str(Path(sys.executable).with_name("preload")))
    parser.add_argument("--quick", action="store_true", help="without the 1e7-pose check")
    args = parser.parse_args()
    ok = True
    with tempfile.TemporaryDirectory() as folder:
        work = Path(folder)
        env = dict(os.environ, PYTHONHASHSEED="0", COLUMNS="100")
        blocked = work / "no-numba"
        blocked.mkdir()
        (blocked / "sitecustomize.py").write_text(NO_NUMBA)
        without = dict(env, PYTHONPATH=str(blocked))
        if args.other is None:
            sides = [(args.preload, env), (args.preload, without)]
            unfast: list[Side] | None = None
        else:
            sides = [(args.other, env), (args.preload, env)]
            unfast = [(args.other, without), (args.preload, without)]
        print(
            "sides: " + " | ".join(f"{p} (PYTHONPATH={e.get('PYTHONPATH', '')})" for p, e in sides)
        )
        for spec in sorted((ROOT / "specs").glob("*.yaml")):
            design = solved(sides[0][0], spec, work / "solves", env)
            for options in ([], ["--format", "json"]):
                name = f"{spec.name} {' '.join(options)}".strip()
                ok &= compare(name, spec, [*design, *options], sides, work)
        cases = derived_specs()
        if not args.quick:
            cases["1e7 markdown"] = (
                whole_spec(10_000_000),
                ["--preloads", PRELOADS, "--no-certify", "--format", "markdown"],
            )
        for name, (document, options) in cases.items():
            spec = work / f"{name.replace(' ', '_').replace('/', '_')}.yaml"
            spec.write_text(yaml.safe_dump(document, sort_keys=False))
            ok &= compare(name, spec, options, sides, work)
            if unfast is not None and name in (
                "3.1e6 json",
                "polygon 1.5e6",
                "orientations 11 x 2e5",
                "failing design 3.1e6",
                "five-bar disk 1.3e6",
            ):
                ok &= compare(f"{name}, numba off", spec, options, unfast, work)
    print("all reports identical" if ok else "SOME REPORTS DIFFER")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
