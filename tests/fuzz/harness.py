"""What every fuzzed run must satisfy, and the strategies that mutate the bundled specs.

A run passes when it exits 0, 1 or 2 (batch: never 3, the internal-error code), raised nothing
but ``SystemExit``, wrote no traceback or warning, and said why in short lines (one line, or one
line per field error). Each run is in-process (``typer.testing.CliRunner``) under a hard time
limit (``SIGALRM``) and an address-space limit, so a hang or a runaway allocation fails the
example instead of stalling the suite or the machine.
"""

from __future__ import annotations

import copy
import math
import re
import resource
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from typer.testing import CliRunner, Result

from preloadcli.cli import app
from tests.conftest import ROOT, SPECS

#: Every fuzzed spec analyses at most this many poses (``analysis.max_poses``): huge sample
#: counts must be refused by the budget, and the accepted ones stay fast.
FUZZ_BUDGET = 4000
#: Hard limit on one command run [s], against a hang: tests never time, so hypothesis has no
#: deadline (a loaded machine took 12.6 s over its former 10 s one for a sound run).
HARD_SECONDS = 30
#: Extra address space one run may take on top of what the test process already has [bytes].
EXTRA_MEMORY = 3 * 1024**3
#: Longest line a message may have; longer means a dump, not a message.
MAX_LINE = 600

BUNDLED = sorted(SPECS.glob("*.yaml")) + [ROOT / "preloadcli" / "templates" / "spec.yaml"]


def fuzz_settings(examples: int) -> settings:
    """Seeded (derandomized) settings: the same examples on every machine, no database, no
    deadline."""
    return settings(
        max_examples=examples,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    )


def bundled(path: Path) -> dict[str, Any]:
    """A bundled spec as data, its pose budget set to :data:`FUZZ_BUDGET`."""
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    data.setdefault("analysis", {})["max_poses"] = FUZZ_BUDGET
    return data


BUNDLED_DATA = {path.name: bundled(path) for path in BUNDLED}


class TimeLimit(BaseException):
    """A run went over :data:`HARD_SECONDS` (BaseException: no ``except Exception`` eats it)."""


@contextmanager
def bounded(seconds: float = HARD_SECONDS) -> Iterator[None]:
    """Run the body under a wall-clock alarm and an address-space limit."""

    def expire(signum: int, frame: object) -> None:
        raise TimeLimit(f"over {seconds} s")

    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    used = _address_space()
    limit = used + EXTRA_MEMORY if used else resource.RLIM_INFINITY
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    previous = signal.signal(signal.SIGALRM, expire)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def _address_space() -> int:
    """This process's virtual memory size [bytes], 0 where /proc is not available."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


runner = CliRunner()


def invoke(args: list[str]) -> Result:
    """Run ``preload ARGS`` in-process, bounded in time and memory."""
    with bounded():
        return runner.invoke(app, args, catch_exceptions=True)


def assert_clean(result: Result, args: list[str], allowed: tuple[int, ...] = (0, 1, 2)) -> None:
    """Exit 0, 1 or 2; no exception, traceback or warning; short lines on stderr."""
    what = f"preload {' '.join(args)}"
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise AssertionError(f"{what}: raised {result.exception!r}") from result.exception
    assert result.exit_code in allowed, f"{what}: exit {result.exit_code}\n{result.stderr}"
    err = result.stderr
    for marker in ("Traceback", "Exception"):
        assert marker not in err, f"{what}: {marker} on stderr\n{err}"
    warning = re.search(r"\b\w+Warning\b", err)  # RuntimeWarning, DeprecationWarning...
    assert warning is None, f"{what}: a Python warning on stderr\n{err}"
    lines = err.splitlines()
    usage_error = result.exit_code == 2 and "Usage:" in err  # click's option errors
    if not usage_error:
        assert len(lines) <= 40, f"{what}: {len(lines)} lines on stderr"
        for line in lines:
            assert len(line) <= MAX_LINE, f"{what}: a line of {len(line)} characters: {line[:200]}"
    if result.exit_code == 2 and not usage_error:
        reason = [line for line in lines if "error: " in line]  # batch: after its progress lines
        assert reason, f"{what}: exit 2 without a reason: {err}"


# --- mutations ------------------------------------------------------------------------------

UNITS = [
    "m", "mm", "um", "deg", "rad", "mrad", "N", "kN", "N*m", "N*m/rad", "N/m", "kg", "furlong",
    "mn", "MM", "degs", "Nmm", "n*m/rad", "newton",
]  # fmt: skip

WEIRD = [
    None, True, False, "", " ", "abc", "1 furlong", "10 kg", "5 N", "5 deg", "-5 mm", "0 mm",
    "1e400 m", "nan mm", "inf", "-inf N", "1e12 m", "1e-13 m", "5 N*m/rad/s", "5 mm mm",
    0, -1, 1, 2, 3, 0.0, -0.0, 10**30, -(10**30), 1e308, -1e308, 1e-300, math.nan, math.inf,
    -math.inf, 1e12, 1e13, 1e-12, 1e-13, [], {}, [1, 2], [[1]], [1, 2, 3, 4], {"a": 1},
    [None, None, None], ["1 mm", "1 mm", "1 mm"], "ccw", "cw", "paper", "robust",
    10**7, 10**9, 10**18, 10**400, -(10**400), "!!python/object:os.system", "1" * 5000,
]  # fmt: skip

quantities = st.builds(
    lambda number, unit: f"{number:g} {unit}",
    st.floats(allow_nan=False, allow_infinity=False, width=32)
    | st.sampled_from([0.0, 1e-15, 1e15, 1e300]),
    st.sampled_from(UNITS),
)
leaves = st.one_of(
    st.sampled_from(WEIRD),
    st.floats(),
    st.integers(min_value=-(10**20), max_value=10**20),
    st.text(max_size=10),
    quantities,
)
values = st.one_of(leaves, st.lists(leaves, max_size=4))


def _locations(node: Any, here: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every key path of a document, parents before children."""
    found = [here]
    if isinstance(node, dict):
        for key, child in node.items():
            found += _locations(child, here + (key,))
    elif isinstance(node, list):
        for index, child in enumerate(node):
            found += _locations(child, here + (index,))
    return found


def _parent(document: Any, location: tuple[Any, ...]) -> Any:
    node = document
    for key in location[:-1]:
        node = node[key]
    return node


_QUANTITY = re.compile(r"^\s*([-+]?[0-9.]+(?:[eE][-+]?[0-9]+)?)\s*(.*)$")

WRENCH_SETS = [
    {"norm_bound": 1.5},
    {"force_bound": "1 N", "moment_bound": "0.5 N*m"},
    {"box": ["1 N", "0.5 N", "0.5 N*m"]},
    {"ellipsoid": ["1 N", "2 N", "0.5 N*m"], "offset": ["0 N", "-0.5 N", "0 N*m"]},
    {"norm_bound": 0},
]


def _scaled(value: Any, factor: float) -> Any:
    """A number, or the number of a quantity string, times ``factor``."""
    if isinstance(value, bool):
        return value
    if isinstance(value, int | float):
        return value * factor
    if isinstance(value, str):
        match = _QUANTITY.match(value)
        if match:
            return f"{float(match.group(1)) * factor:g} {match.group(2)}".strip()
    return value


def _gentle(draw: st.DrawFn, document: dict[str, Any]) -> None:
    """A change that keeps the spec plausible: a quantity scaled, a method or wrench set swapped."""
    action = draw(st.sampled_from(["scale", "scale", "scale", "method", "wrench", "modes"]))
    if action == "method":
        document["method"] = draw(st.sampled_from(["paper", "robust"]))
    elif action == "wrench" and isinstance(document.get("wrench"), dict):
        cases = document["wrench"].get("cases")
        document["wrench"] = copy.deepcopy(draw(st.sampled_from(WRENCH_SETS)))
        if cases is not None:
            document["wrench"]["cases"] = cases
    elif action == "modes" and isinstance(document.get("robot"), dict):
        document["robot"]["working_mode"] = draw(
            st.lists(st.sampled_from([-1, 1]), min_size=3, max_size=3)
        )
    else:
        places = [
            p
            for p in _locations(document)
            if p
            and p[0] not in ("analysis", "schema_version")
            and _scaled(_parent(document, p)[p[-1]], 2.0) != _parent(document, p)[p[-1]]
        ]
        if places:
            place = draw(st.sampled_from(places))
            factor = draw(st.sampled_from([0.0, -1.0, 0.5, 0.9, 1.1, 1.5, 2.0, 1e-3, 1e3]))
            parent = _parent(document, place)
            parent[place[-1]] = _scaled(parent[place[-1]], factor)


def _harsh(draw: st.DrawFn, document: dict[str, Any]) -> None:
    """A key deleted or added, or a value replaced by anything (mostly invalid)."""
    places = [p for p in _locations(document) if p and p[0] != "analysis"]
    if not places:
        return
    place = draw(st.sampled_from(places))
    parent = _parent(document, place)
    key = place[-1]
    action = draw(st.sampled_from(["delete", "replace", "replace", "extra"]))
    if action == "delete":
        del parent[key]
    elif action == "extra":
        target = parent[key] if isinstance(parent[key], dict | list) else parent
        if isinstance(target, dict):
            name = draw(st.sampled_from(["extra", "samples", "radius", "Robot", "x"]))
            target[name] = draw(values)
        else:
            target.append(draw(values))
    else:
        parent[key] = draw(values)


@st.composite
def mutated_specs(draw: st.DrawFn, names: list[str] | None = None) -> dict[str, Any]:
    """A bundled spec with up to three plausible changes (scaled quantities, another method,
    wrench set or working mode) and up to two harsh ones (a key deleted or added, a value
    replaced by a wrong type, NaN, inf, a bad unit...). ``analysis`` is left alone, so the pose
    budget holds."""
    name = draw(st.sampled_from(names or sorted(BUNDLED_DATA)))
    document = copy.deepcopy(BUNDLED_DATA[name])
    for _ in range(draw(st.integers(0, 3))):
        _gentle(draw, document)
    for _ in range(draw(st.integers(0, 2))):
        _harsh(draw, document)
    return document


def dump(document: Any) -> str:
    """YAML text (NaN and infinities as .nan / .inf), emitted by libyaml where PyYAML has it
    (the same representer as ``yaml.safe_dump``; the pure-Python emitter took a seventh of the
    fuzz tests' time on the large documents)."""
    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    return yaml.dump(document, Dumper=dumper, sort_keys=False, allow_unicode=True)
