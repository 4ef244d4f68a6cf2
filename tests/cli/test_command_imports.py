"""A command imports only what it uses (issue 24, item 1): numba and the compiled kernel only
when the kernel runs compiled (from 2e6 poses), matplotlib only with ``--plot``, Dask and
pyarrow only for their options. Each command runs in a fresh interpreter, which then lists the
heavy packages it has loaded."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT, SPECS

#: The optional packages whose import costs a start-up (numba and llvmlite about 0.3 s here).
HEAVY = ("numba", "llvmlite", "matplotlib", "dask", "distributed", "pyarrow", "sympy")

PROGRAM = """
import json, sys
from preloadcli.cli import main
arguments, heavy = json.loads(sys.argv[1]), json.loads(sys.argv[2])
sys.argv = ["preload", *arguments]
code = 0
try:
    main()
except SystemExit as exit:
    code = exit.code
loaded = sorted({m.split(".")[0] for m in sys.modules} & set(heavy))
print(json.dumps({"code": code, "loaded": loaded}), file=sys.__stderr__)
"""


def _loaded(arguments: list[str]) -> tuple[int, list[str]]:
    """The exit code of ``preload ARGUMENTS`` and the heavy packages it imported."""
    done = subprocess.run(
        [sys.executable, "-c", PROGRAM, json.dumps(arguments), json.dumps(HEAVY)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    outcome = json.loads(done.stderr.strip().splitlines()[-1])
    return outcome["code"], outcome["loaded"]


@pytest.mark.parametrize(
    "arguments",
    [
        ["solve", str(SPECS / "wei-simaan-2010-path.yaml")],
        ["check", str(SPECS / "wei-simaan-2010-path.yaml"), "--preloads", "0.6048,0.8102,0.9913"],
        ["--help"],
    ],
    ids=["solve", "check", "help"],
)
def test_a_small_command_imports_no_heavy_package(arguments: list[str], tmp_path: Path) -> None:
    output = [] if arguments == ["--help"] else ["-o", str(tmp_path / "out")]
    code, loaded = _loaded([*arguments, *output])
    assert code in (0, None) and loaded == [], (code, loaded)


def test_plot_imports_matplotlib_and_only_then(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    spec = str(SPECS / "wei-simaan-2010-path.yaml")
    arguments = ["statics", spec, "-o", str(tmp_path / "out"), "--plot", str(tmp_path / "figures")]
    code, loaded = _loaded(arguments)
    assert code in (0, None) and "matplotlib" in loaded and "numba" not in loaded, loaded
