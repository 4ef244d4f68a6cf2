"""Fuzzing the inputs besides the spec's keys: files that are not regular files (as the spec,
a CSV path or a ``--preloads`` report), CSV contents, CSV paths in and out of the spec's folder,
report contents, specs on standard input, and signals while input is read. Every run exits 0, 1
or 2 with short lines and no traceback (see :mod:`tests.fuzz.harness`), and no message quotes
more than 40 characters of a file."""

from __future__ import annotations

import copy
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
from hypothesis import event, given
from hypothesis import strategies as st
from hypothesis.control import currently_in_test_context

from preloadcli.cli import app
from preloadcli.spec.files import MAX_SPEC_BYTES
from preloadcli.spec.text import MAX_QUOTED
from tests.fuzz.harness import (
    BUNDLED_DATA,
    assert_clean,
    bounded,
    dump,
    fuzz_settings,
    mutated_specs,
    runner,
)

PATH_DATA = BUNDLED_DATA["wei-simaan-2010-path.yaml"]
HEADER = "x [mm], y [mm], theta [deg]"
#: A line no message may reproduce beyond MAX_QUOTED characters.
SECRET = "root:$6$" + "s3cr3t" * 10 + ":19000:0:99999:7:::"


def _run(args: list[str], allowed: tuple[int, ...] = (0, 1, 2), stdin: str | None = None) -> Any:
    with bounded():
        result = runner.invoke(app, args, input=stdin, catch_exceptions=True)
    assert_clean(result, args, allowed)
    assert SECRET[: MAX_QUOTED + 1] not in result.stderr, result.stderr
    assert SECRET[: MAX_QUOTED + 1] not in result.stdout, result.stdout
    if currently_in_test_context():  # --hypothesis-show-statistics: how often each exit code
        event(f"{args[0]} exit {result.exit_code}")
    return result


def _csv_spec(
    folder: Path, csv: str, allow_outside: bool = False, max_poses: int | None = None
) -> Path:
    """The paper's path spec in ``folder`` with ``task.path.csv: csv``."""
    document = copy.deepcopy(PATH_DATA)
    document["task"] = {"path": {"csv": csv}}
    if max_poses is not None:
        document["analysis"]["max_poses"] = max_poses
    if allow_outside:
        document["task"]["path"]["allow_outside"] = True
    spec = folder / "spec.yaml"
    spec.write_text(dump(document), encoding="utf-8")
    return spec


# --- files that are not regular files -----------------------------------------------------------


@contextmanager
def _special(tmp: Path, kind: str) -> Iterator[Path]:
    """A file of the given kind, under tmp (or a system one), removed afterwards."""
    if kind == "fifo":
        path = tmp / "fifo.yaml"
        os.mkfifo(path)
    elif kind == "socket":
        path = tmp / "sock.yaml"
        server = socket.socket(socket.AF_UNIX)
        server.bind(str(path))
    elif kind == "folder":
        path = tmp / "folder.yaml"
        path.mkdir()
    elif kind == "link-to-fifo":
        os.mkfifo(tmp / "target")
        path = tmp / "link.yaml"
        path.symlink_to(tmp / "target")
    elif kind == "broken-link":
        path = tmp / "broken.yaml"
        path.symlink_to(tmp / "nowhere")
    elif kind == "huge":
        path = tmp / "huge.yaml"
        with open(path, "wb") as stream:
            stream.truncate(1 << 40)  # sparse: 1 TiB that nothing may read
    elif kind == "empty":
        path = tmp / "empty.yaml"
        path.write_bytes(b"")
    else:
        path = Path(kind)  # /dev/zero, /dev/null, /dev/urandom, /proc/self/status
    try:
        yield path
    finally:
        if kind == "socket":
            server.close()


SPECIAL = [
    "fifo", "socket", "folder", "link-to-fifo", "broken-link", "huge", "empty", "/dev/zero",
    "/dev/null", "/dev/urandom", "/proc/self/status", "/proc/self/environ",
]  # fmt: skip


@pytest.mark.parametrize("kind", SPECIAL)
@pytest.mark.parametrize("command", ["solve", "check", "statics", "stiffness"])
def test_a_spec_that_is_not_a_regular_file(kind: str, command: str, tmp_path: Path) -> None:
    with _special(tmp_path, kind) as path:
        _run([command, str(path)], allowed=(2,))


@pytest.mark.parametrize("kind", SPECIAL)
@pytest.mark.parametrize("command", ["solve", "check"])
def test_a_csv_path_that_is_not_a_regular_file(kind: str, command: str, tmp_path: Path) -> None:
    """Named by absolute path with allow_outside (else the folder rule refuses it first)."""
    with _special(tmp_path, kind) as path:
        spec = _csv_spec(tmp_path, str(path), allow_outside=True)
        options = ["--preloads", "1,1,1"] if command == "check" else []
        _run([command, str(spec), *options], allowed=(2,))


@pytest.mark.parametrize("kind", SPECIAL)
def test_a_preloads_report_that_is_not_a_regular_file(kind: str, tmp_path: Path) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text(dump(PATH_DATA), encoding="utf-8")
    with _special(tmp_path, kind) as path:
        _run(["check", str(spec), "--preloads", str(path)], allowed=(2,))


# --- CSV contents ---------------------------------------------------------------------------

plausible = st.floats(-5.0, 5.0).map(lambda v: f"{v:.4g}")  # [mm] or [deg]: reachable
cells = st.one_of(
    plausible,
    plausible,
    plausible,
    plausible,
    st.floats(-1e3, 1e3).map(str),
    st.sampled_from(
        ["", " ", "nan", "inf", "-inf", "1e308", "1e400", "-0", "1_000", "0x10", "1,5", '"1"',
         "1" * 5000, "9" * 400, "\x00", "\u00a0", "\u0661", "1e", ".", SECRET]
    ),
    st.text(st.characters(exclude_categories=("Cs",)), max_size=8),
    st.integers(40, 200_000).map(lambda n: "7" * n),  # beyond the csv module's field limit too
)  # fmt: skip
headers = st.one_of(
    st.just(HEADER),
    st.just(HEADER),
    st.sampled_from(
        ["theta [deg], x (mm), Y [cm]", "x [mm], y [mm]", "x [mm], y [mm], theta [mm]",
         "x [mm], y [mm], theta [deg], z [mm]", "x [mn], y [mm], theta [deg]", "x, y, theta",
         "x [mm],,theta [deg]", SECRET, "x [" + "m" * 300 + "], y [mm], theta [deg]", ""]
    ),
)  # fmt: skip


@st.composite
def csv_texts(draw: st.DrawFn) -> bytes:
    """A header and a few rows of cells, with blank lines, CRLF, a BOM or bad bytes; a third
    of them a valid file of reachable poses."""
    valid = draw(st.integers(0, 2)) == 0
    lines = [HEADER if valid else draw(headers)]
    for _ in range(draw(st.integers(2, 5) if valid else st.integers(0, 5))):
        width = 3 if valid else draw(st.sampled_from([3, 3, 3, 3, 3, 2, 4]))
        lines.append(",".join(draw(plausible if valid else cells) for _ in range(width)))
        if draw(st.booleans()):
            lines.append("")
    newline = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    raw = newline.join(lines).encode("utf-8")
    prefix = draw(st.sampled_from([b"", b"", b"", b"", b"\xef\xbb\xbf", b"\xff\xfe"]))
    return prefix + raw


@fuzz_settings(examples=80)
@given(text=csv_texts(), command=st.sampled_from(["solve", "check", "statics"]))
def test_csv_contents(text: bytes, command: str, tmp_path_factory: pytest.TempPathFactory) -> None:
    folder = tmp_path_factory.mktemp("csv")
    (folder / "poses.csv").write_bytes(text)
    spec = _csv_spec(folder, "poses.csv")
    options = ["--preloads", "1,1,1"] if command == "check" else []
    _run([command, str(spec), *options])


# --- CSV paths ----------------------------------------------------------------------------------

NAMES = [
    "poses.csv", "./poses.csv", "sub/../poses.csv", "../secret.csv", "../../../../etc/passwd",
    "/etc/passwd", "/etc/shadow", "/proc/self/environ", "/proc/self/cmdline", "link-out.csv",
    "link-in.csv", "loop.csv", "sub", "", ".", "..", "poses.csv/", "~/poses.csv", "a" * 300,
    "a" * 5000, "a\x00b.csv", "\u202eevil.csv", "missing.csv", "../specs/poses.csv",
]  # fmt: skip


#: Names that resolve outside the spec's folder (tmp/specs).
OUTSIDE = {
    "../secret.csv", "../../../../etc/passwd", "/etc/passwd", "/etc/shadow",
    "/proc/self/environ", "/proc/self/cmdline", "link-out.csv", "..",
}  # fmt: skip
#: Names of the folder's valid CSV file.
READABLE = {
    "poses.csv", "./poses.csv", "poses.csv/", "sub/../poses.csv", "link-in.csv",
    "../specs/poses.csv",
}  # fmt: skip


@pytest.mark.parametrize("name", NAMES, ids=range(len(NAMES)))
@pytest.mark.parametrize("outside", ["no", "spec", "option"])
def test_csv_paths(name: str, outside: str, tmp_path: Path) -> None:
    """Any name, in or out of the spec's folder, allowed out or not: a clean outcome; the
    folder's file is read, a file outside it is refused unless allowed, the rest are errors."""
    (tmp_path / "secret.csv").write_text(SECRET + "\n")
    folder = tmp_path / "specs"
    (folder / "sub").mkdir(parents=True)
    (folder / "poses.csv").write_text(f"{HEADER}\n0, 0, 0\n1, 0, 0\n")
    (folder / "link-out.csv").symlink_to(tmp_path / "secret.csv")
    (folder / "link-in.csv").symlink_to(folder / "poses.csv")
    (folder / "loop.csv").symlink_to(folder / "loop.csv")
    spec = _csv_spec(folder, name, allow_outside=outside == "spec")
    options = ["--allow-outside"] if outside == "option" else []
    result = _run(["solve", str(spec), *options])
    if name in READABLE:
        assert result.exit_code in (0, 1), result.stderr
    else:
        assert result.exit_code == 2
    if name in OUTSIDE and outside == "no":
        assert "outside the spec's folder" in result.stderr, result.stderr


# --- --preloads reports ---------------------------------------------------------------------

numbers = st.one_of(
    st.floats(0.0, 2.0).map(repr),
    st.floats(0.0, 2.0).map(repr),
    st.floats(-2.0, 2.0).map(repr),
    st.sampled_from(
        ["1e308", "-1e308", "1e400", "NaN", "Infinity", "-Infinity", "1" * 5000, "1" * 400,
         "true", "null", '"1"', '"1 N*m"', "[]", "{}", "0"]
    ),
)  # fmt: skip


@st.composite
def report_texts(draw: st.DrawFn) -> str:
    """JSON text of a report-like document with weird preloads, home pose and spec."""
    kind = draw(st.sampled_from(["report", "report", "report", "nested", "list", "cut"]))
    if kind == "nested":
        depth = draw(st.sampled_from([10, 1000, 100_000]))
        return '{"preloads": ' + "[" * depth + "]" * depth + "}"
    if kind == "list":
        return "[" + ", ".join(draw(st.lists(numbers, max_size=4))) + "]"
    preloads = ", ".join(draw(st.lists(numbers, min_size=3, max_size=3) | st.lists(numbers)))
    home = ", ".join(draw(st.lists(numbers, min_size=3, max_size=3)))
    parts = [f'"preloads": [{preloads}]']
    if draw(st.booleans()):
        parts.append(f'"home_pose": [{home}]')
    if draw(st.booleans()):
        parts.append('"spec": ' + draw(st.sampled_from(["{}", "[]", '{"robot": 1}', "null"])))
    text = "{" + ", ".join(parts) + "}"
    return text[: draw(st.integers(1, len(text)))] if kind == "cut" else text


@fuzz_settings(examples=80)
@given(text=report_texts())
def test_report_contents(text: str, tmp_path_factory: pytest.TempPathFactory) -> None:
    folder = tmp_path_factory.mktemp("report")
    spec = folder / "spec.yaml"
    spec.write_text(dump(PATH_DATA), encoding="utf-8")
    report = folder / "report.json"
    report.write_text(text, encoding="utf-8")
    _run(["check", str(spec), "--preloads", str(report)])


def test_a_report_whose_preload_overflows_a_float_is_refused(tmp_path: Path) -> None:
    """Found by the fuzz above with other examples: a JSON integer beyond a float's range in a
    report's preloads exited 3 (OverflowError); it is an invalid --preloads file (exit 2)."""
    spec = tmp_path / "spec.yaml"
    spec.write_text(dump(PATH_DATA), encoding="utf-8")
    report = tmp_path / "report.json"
    report.write_text('{"preloads": [0.0, 0.0, 1' + "1" * 400 + "]}", encoding="utf-8")
    result = _run(["check", str(spec), "--preloads", str(report), "--no-certify"], allowed=(2,))
    assert "preloads" in result.stderr


# --- specs on standard input --------------------------------------------------------------------


@fuzz_settings(examples=40)
@given(
    document=mutated_specs(),
    command=st.sampled_from(["solve", "check", "statics"]),
    tail=st.sampled_from(["", "\n", "# " + "x" * MAX_SPEC_BYTES, "\x00", "\ufeff"]),
)
def test_specs_on_standard_input(document: Any, command: str, tail: str) -> None:
    """What is fuzzed is reading the spec from standard input: the sampled verdict; the same
    mutated specs are certified from files by tests/fuzz/test_fuzz_commands.py."""
    options = ["--preloads", "1,1,1"] if command == "check" else []
    if command in ("solve", "check"):
        options.append("--no-certify")
    _run([command, "-", *options], stdin=dump(document) + tail)


# --- signals while input is read ------------------------------------------------------------

PRELOAD = [sys.executable, "-m", "preloadcli"]


def _reading(pid: int, path: Path | None) -> bool:
    """Whether process ``pid`` is reading ``path`` (an open descriptor on it), or standard input
    (blocked in read(0, ...)) when ``path`` is None."""
    try:
        if path is None:
            fields = Path(f"/proc/{pid}/syscall").read_text().split()
            return fields[:2] == ["0", "0x0"]  # the read system call, on file descriptor 0
        for fd in Path(f"/proc/{pid}/fd").iterdir():
            if os.readlink(fd) == str(path):
                return True
    except OSError:
        pass
    return False


def _interrupt(args: list[str], path: Path | None, sig: int, tmp: Path) -> subprocess.Popen[str]:
    """Start ``preload ARGS``, wait until it reads ``path`` (or stdin), send ``sig``."""
    process = subprocess.Popen(
        PRELOAD + args,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp,
    )
    deadline = time.monotonic() + 20
    while not _reading(process.pid, path) and process.poll() is None:
        assert time.monotonic() < deadline, "the run never started reading its input"
        time.sleep(0.001)
    process.send_signal(sig)
    return process


@pytest.mark.skipif(not Path("/proc/self/syscall").exists(), reason="needs Linux /proc")
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize("source", ["stdin", "csv"])
def test_a_signal_while_input_is_read(sig: int, source: str, tmp_path: Path) -> None:
    """Ctrl-C (SIGINT) while a spec is read from standard input, or while a large CSV is read:
    exit 130 and no traceback; SIGTERM: the process ends by the signal. Never a report, never
    an output file."""
    output = tmp_path / "report.json"
    if source == "stdin":
        args, path = ["solve", "-", "-o", str(output)], None
    else:
        path = tmp_path / "poses.csv"
        with open(path, "w", encoding="utf-8") as stream:
            stream.write(HEADER + "\n")
            stream.writelines(f"{k % 7}.25, {k % 5}.5, {k % 3}\n" for k in range(500_000))
        spec = _csv_spec(tmp_path, "poses.csv", max_poses=10**7)  # all rows are read
        args = ["check", str(spec), "--preloads", "1,1,1"]
        args += ["-o", str(output)]
    process = _interrupt(args, path, sig, tmp_path)
    out, err = process.communicate(timeout=30)
    expected = 130 if sig == signal.SIGINT else -sig
    assert process.returncode == expected, (process.returncode, err)
    assert "Traceback" not in err and out == "" and len(err.splitlines()) <= 1, err
    assert not output.exists()
