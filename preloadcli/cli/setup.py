"""``preload init`` and ``preload schema``: a template spec, and the JSON Schemas."""

from __future__ import annotations

import sys

from preloadcli.cli import render
from preloadcli.cli.app import app, message, run
from preloadcli.cli.options import ForceOption, InitFileArgument, SchemaReportOption
from preloadcli.errors import SpecError


@app.command(name="init", short_help="Write a commented template spec that solves as written.")
def init_spec(file: InitFileArgument = None, force: ForceOption = False) -> None:
    """Write a template spec, every key explained with its units and allowed values in comments.

    It loads and solves as written (the paper's Sec. 6.2.1 robot on a 10 mm circle). Exit 0, or
    2 when FILE exists (unless --force) or cannot be written.
    """

    def body() -> int:
        from importlib.resources import files

        from preloadcli.reports.output import write_atomic

        text = files("preloadcli.templates").joinpath("spec.yaml").read_text(encoding="utf-8")
        if file is None:
            sys.stdout.write(text)
            return 0
        if (file.exists() or file.is_symlink()) and not force:
            raise SpecError(f"FILE {file}: exists already; give --force to overwrite it")
        render.check_outputs([("FILE", file)], [])
        write_atomic(file, text, "FILE")
        message(f"wrote {file}; run: preload solve {file}")
        return 0

    run(body)


@app.command()
def schema(report: SchemaReportOption = None) -> None:
    """Print the JSON Schema of a spec (for editor validation), or of a report (--report)."""

    def body() -> int:
        import json

        from preloadcli.reports.schema import report_schema, spec_schema

        document = spec_schema() if report is None else report_schema(report)
        sys.stdout.write(json.dumps(document, indent=2) + "\n")
        return 0

    run(body)
