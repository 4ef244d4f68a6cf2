"""The stages of one ``preload solve SPEC`` in this fresh interpreter (benchmarks/startup.py runs
it): ``python benchmarks/solve_stages.py SPEC [OUTPUT]`` prints each stage's wall and CPU
seconds as one JSON line.

The stages replay :func:`preloadcli.cli.design.solve` step by step, the same calls in the same
order, each import of a library or a layer timed where the command first meets it: the
libraries (numpy, pydantic and its first use, typer, yaml), the command line
(``preloadcli.cli``), the spec's models, loading the spec (the spec models' schemas are built at
their first use), the report models (and the check of the outputs), the analysis's modules
(those of the solve and its certification: ``preloadcli.analysis`` imports its names on first
use; and the conversion of its results to reports), the solve, the certifier (the certification
of the solved design, ``certify_design`` clocked) and the report (converted, rendered and
written; a text report as on a pipe). Only ``os``, ``sys`` and ``time`` are imported before the
first stage.
"""

from __future__ import annotations

import os
import sys
import time

STAGES = (
    "numpy",
    "pydantic",
    "typer",
    "yaml",
    "command line",
    "spec models",
    "spec load",
    "report models",
    "analysis modules",
    "solve",
    "certifier",
    "report",
)
"""The stages in the order the command meets them."""


def stages(spec: str, output: str | None) -> dict[str, tuple[float, float]]:
    """One run of the command's stages: each stage's wall and CPU seconds, by name."""
    found: dict[str, tuple[float, float]] = {}
    clock = [time.perf_counter(), time.process_time()]

    def done(name: str, inside: tuple[float, float] | None = None) -> None:
        wall, cpu = time.perf_counter() - clock[0], time.process_time() - clock[1]
        if inside is None:
            found[name] = (wall, cpu)
        else:  # the certification's share of the solve
            found[name] = (wall - inside[0], cpu - inside[1])
            found["certifier"] = inside
        clock[:] = [time.perf_counter(), time.process_time()]

    import numpy  # noqa: F401

    done("numpy")
    import pydantic  # noqa: F401
    from pydantic import BaseModel, Field, TypeAdapter, create_model  # noqa: F401

    TypeAdapter(int).validate_python(1)  # pydantic's first use: its plugins looked up
    done("pydantic")
    import typer  # noqa: F401

    done("typer")
    import yaml  # noqa: F401

    done("yaml")
    from pathlib import Path

    from preloadcli import cli, commands  # noqa: F401  (cli: the commands, as the script)
    from preloadcli.cli import render

    done("command line")
    import preloadcli.spec  # noqa: F401

    done("spec models")
    path = Path(spec)
    target = None if output is None else Path(output)
    loaded = render.load(path, False, "solve")
    done("spec load")
    from preloadcli.reports import output as outputs  # noqa: F401

    render.prepare(path, loaded, [("--output", target)], None, (target, None))
    done("report models")
    from preloadcli import analysis
    from preloadcli.analysis import certification, design  # noqa: F401  (the solve's modules)
    from preloadcli.reports import convert

    done("analysis modules")
    certify_design, certifying = design.certify_design, [0.0, 0.0]

    def timed(*args: object, **options: object) -> object:  # the certification, clocked
        start = time.perf_counter(), time.process_time()
        try:
            return certify_design(*args, **options)  # type: ignore[arg-type]
        finally:
            certifying[0] += time.perf_counter() - start[0]
            certifying[1] += time.process_time() - start[1]

    design.certify_design = timed  # type: ignore[assignment]
    budget = render.budget(loaded, None, None, None)
    result = analysis.solve(loaded, certify=True, budget=budget)
    done("solve", (certifying[0], certifying[1]))
    report = convert.solve_report(result)
    shown = sys.stdout
    sys.stdout = open(os.devnull, "w", encoding="utf-8")  # not a terminal, as on a pipe
    try:
        render.emit(report, target, None)
        render.solve_messages(report, commands.SolveRun(report, result))
    finally:
        sys.stdout.close()
        sys.stdout = shown
    done("report")
    return found


if __name__ == "__main__":
    figures = stages(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None)
    import json

    print(json.dumps(figures))
