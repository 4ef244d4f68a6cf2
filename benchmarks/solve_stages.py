"""The stages of one ``preload solve SPEC`` in this fresh interpreter (benchmarks/startup.py runs
it): ``python benchmarks/solve_stages.py SPEC [OUTPUT]`` prints each stage's wall and CPU
seconds as one JSON line.

The stages replay :func:`preloadcli.cli.design.solve` step by step, the same calls in the same
order, each import of a library or a layer timed where the command first meets it: the
libraries (numpy, pydantic, typer, yaml), the command line (``preloadcli.cli``), the spec's
models, loading the spec (the spec models' schemas are built at their first use), the report
models (and the check of the outputs), the analysis's modules (and the conversion of its
results to reports), the solve, the certifier (its
own clock) and the report (converted, rendered and written; a text report as on a pipe). Only
``os``, ``sys`` and ``time`` are imported before the first stage.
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

    def done(name: str, certifier: float | None = None) -> None:
        wall, cpu = time.perf_counter() - clock[0], time.process_time() - clock[1]
        if certifier is None:
            found[name] = (wall, cpu)
        else:  # the certifier's share of the solve, by its own clock
            found[name] = (wall - certifier, cpu - certifier)
            found["certifier"] = (certifier, certifier)
        clock[:] = [time.perf_counter(), time.process_time()]

    import numpy  # noqa: F401

    done("numpy")
    import pydantic  # noqa: F401
    from pydantic import BaseModel, TypeAdapter, create_model  # noqa: F401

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
    from preloadcli.analysis import certification  # noqa: F401
    from preloadcli.reports import convert

    done("analysis modules")
    budget = render.budget(loaded, None, None, None)
    result = analysis.solve(loaded, certify=True, budget=budget)
    done("solve", result.certification.certificate.seconds)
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
