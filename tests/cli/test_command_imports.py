"""A command imports only what it uses (issue 24, item 1): numba and the compiled kernel only
when the kernel runs compiled (from 2e6 poses) or the certifier's enclosures have taken
``SETTINGS.compile_after`` seconds, matplotlib only with ``--plot``. Each command runs in a
fresh interpreter (the interval layer left to ``auto``, and the certifier's switch to the
compiled layer after a second of enclosures turned off: a loaded machine would otherwise reach
it), which then lists the heavy packages it has loaded."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT, SPECS

#: The optional packages whose import costs a start-up (numba and llvmlite about 0.3 s here).
HEAVY = ("numba", "llvmlite", "matplotlib", "dask", "distributed", "pyarrow", "sympy")

PROGRAM = """
import dataclasses, json, math, sys
from preloadcli.cli import main
from preloadcli.core import box_quantities
box_quantities.SETTINGS = dataclasses.replace(box_quantities.SETTINGS, compile_after=math.inf)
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
        env={**os.environ, "PRELOADCLI_INTERVALS": "auto"},
        timeout=300,
    )
    lines = done.stderr.strip().splitlines()
    assert lines and lines[-1].startswith("{"), done.stderr
    outcome = json.loads(lines[-1])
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


NUMBA_WITHOUT_LINALG = """
import sys
import numpy as np
from preloadcli.core import compiled
numba = compiled.numba_module()
loaded = "scipy.linalg" in sys.modules
assert "numba.np.arraymath" in sys.modules  # the registry that would have imported it
import scipy.linalg  # a later import is the real module
solved = scipy.linalg.solve(np.eye(2), np.ones(2)).tolist()
dot = numba.njit(lambda a, b: np.dot(a, b))(np.ones(3), np.ones(3))  # BLAS still compiles
print(loaded, solved, dot)
"""


def test_numba_is_loaded_without_scipy_linalg_which_still_imports_after() -> None:
    """``compiled.numba_module`` loads numba's array registry without ``scipy.linalg`` (0.2-0.3
    s of a big check), and leaves it importable and numba's ``np.dot`` compilable after."""
    pytest.importorskip("numba")
    done = subprocess.run(
        [sys.executable, "-c", NUMBA_WITHOUT_LINALG],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=dict(os.environ, PYTHONPATH=str(ROOT)),
        check=False,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False", "[1.0,", "1.0]", "3.0"]
