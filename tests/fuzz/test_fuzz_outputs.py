"""Fuzzing the output paths (issue 15): every option that names an output (``-o``, ``--map``,
``--forces``, ``--plot``, ``batch --json`` and ``--junit``, ``init FILE``) given every kind of
path: new and existing files, folders, devices, FIFOs, sockets, links (to the spec, to a folder,
dangling, in a loop), the run's inputs under other spellings (``..``, symbolic and hard links),
missing and non-folder parents, names too long or with control characters. Every run exits 0, 1
or 2 with short lines and no traceback (see :mod:`tests.fuzz.harness`), never changes an input,
never leaves a temporary file, and a run that succeeds leaves a whole regular file. Also: Ctrl-C
while a large output is being written leaves neither it nor a temporary file."""

from __future__ import annotations

import copy
import json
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

from preloadcli.reports.output import TEMPORARY_PATTERN
from tests.fuzz.harness import BUNDLED_DATA, assert_clean, dump, fuzz_settings, invoke

#: A path task of a few poses, with a CSV file; and a small disk workspace. Both have a design,
#: so that a batch checks them (quickly).
PATH_DATA = copy.deepcopy(BUNDLED_DATA["wei-simaan-2010-path.yaml"])
PATH_DATA["task"] = {"path": {"csv": "poses.csv"}}
DISK_DATA = copy.deepcopy(BUNDLED_DATA["wei-simaan-2010-disk.yaml"])
DISK_DATA["task"]["workspace"]["resolution"] = "2 mm"
DISK_DATA["task"]["workspace"]["boundary_samples"] = 24
for _data in (PATH_DATA, DISK_DATA):
    _data["design"] = {"preloads": ["1 N*m", "1 N*m", "1 N*m"]}
POSES = "x [mm], y [mm], theta [deg]\n" + "".join(f"{k % 4}, {k % 3}, 0\n" for k in range(12))

KINDS = [
    "new", "new", "existing", "folder", "spec", "spec-dotted", "spec-symlink", "spec-hardlink",
    "csv", "report", "dangling-link", "link-to-folder", "link-loop", "/dev/null", "/dev/full",
    "fifo", "socket", "missing-parent", "file-parent", "long-name", "long-path", "escape-name",
    "unicode-name", "dot", "dotdot", "trailing-slash", "spaces",
]  # fmt: skip
#: Kinds a run may write to (others must be refused with exit 2). A trailing slash is gone
#: once the command line has made the argument a path: "out.json/" is "out.json".
WRITABLE = {
    "new", "existing", "dangling-link", "escape-name", "unicode-name", "spaces", "trailing-slash"
}  # fmt: skip

#: (command line, the suffix a target gets, the files the run reads).
#: Every solve, check and batch runs --no-certify: what is fuzzed is where the outputs go, which
#: the certifier does not touch (it only adds fields to the same reports), and it took four
#: fifths of the time; the certified commands are fuzzed in tests/fuzz/test_fuzz_commands.py.
RUNS = [
    (["solve", "{path}", "--no-certify", "-o", "{out}"], ".json", ("path", "csv")),
    (["solve", "{path}", "--no-certify", "-f", "md", "-o", "{out}"], ".md", ("path", "csv")),
    (["check", "{path}", "--no-certify", "--preloads", "1,1,1", "-f", "json", "-o", "{out}"],
     ".json", ("path", "csv")),
    (["check", "{path}", "--no-certify", "--preloads", "{report}", "-f", "text", "-o", "{out}"],
     ".txt", ("path", "csv", "report")),
    (["check", "{path}", "--no-certify", "--preloads", "1,1,1", "--forces", "{out}"], ".csv",
     ("path", "csv")),
    (["check", "{disk}", "--no-certify", "--preloads", "1,1,1", "--map", "{out}"], ".csv",
     ("disk",)),
    (["check", "{disk}", "--no-certify", "--preloads", "1,1,1", "--map", "{out}"], ".npz",
     ("disk",)),
    (["statics", "{path}", "-f", "json", "-o", "{out}"], ".json", ("path", "csv")),
    (["batch", "{folder}", "--no-certify", "--jobs", "1", "--json", "{out}"], ".json",
     ("path", "disk", "csv")),
    (["batch", "{folder}", "--no-certify", "--jobs", "1", "--junit", "{out}"], ".xml",
     ("path", "disk", "csv")),
    (["init", "{out}", "--force"], ".yaml", ()),
]  # fmt: skip
Run = tuple[list[str], str, tuple[str, ...]]


@contextmanager
def _scene(tmp: Path) -> Iterator[dict[str, Path]]:
    """A folder with a path spec and its CSV file, a disk spec and a solve report."""
    folder = tmp / "specs"
    folder.mkdir()
    (folder / "poses.csv").write_text(POSES)
    path = folder / "path.yaml"
    path.write_text(dump(PATH_DATA))
    disk = folder / "disk.yaml"
    disk.write_text(dump(DISK_DATA))
    report = tmp / "report.json"
    report.write_text(json.dumps({"preloads": [1, 1, 1], "home_pose": [0.0, 0.0, 0.0]}))
    yield {"folder": folder, "path": path, "disk": disk, "report": report, "tmp": tmp}


def _target(
    kind: str, suffix: str, scene: dict[str, Path], spec: Path, server: socket.socket
) -> str:
    """An output path of the given kind (``spec``: the spec of the run)."""
    tmp, path = scene["tmp"], spec
    out = tmp / f"out{suffix}"
    if kind == "existing":
        out.write_text("previous\n")
    elif kind == "folder":
        out.mkdir()
    elif kind == "spec":
        return str(path)
    elif kind == "spec-dotted":
        return str(scene["folder"] / ".." / "specs" / spec.name)
    elif kind == "spec-symlink":
        out.symlink_to(path)
    elif kind == "spec-hardlink":
        os.link(path, out)
    elif kind == "csv":
        return str(scene["folder"] / "poses.csv")
    elif kind == "report":
        return str(scene["report"])
    elif kind == "dangling-link":
        out.symlink_to(tmp / f"nowhere{suffix}")
    elif kind == "link-to-folder":
        (tmp / "a-folder").mkdir()
        out.symlink_to(tmp / "a-folder")
    elif kind == "link-loop":
        out.symlink_to(out)
    elif kind in ("/dev/null", "/dev/full"):
        return kind
    elif kind == "fifo":
        os.mkfifo(out)
    elif kind == "socket":
        server.bind(str(out))
    elif kind == "missing-parent":
        return str(tmp / "missing" / f"out{suffix}")
    elif kind == "file-parent":
        return str(path / f"out{suffix}")
    elif kind == "long-name":
        return str(tmp / ("n" * 300 + suffix))
    elif kind == "long-path":
        return str(tmp) + ("/" + "p" * 200) * 25 + f"/out{suffix}"
    elif kind == "escape-name":
        return str(tmp / f"out\x1b[2J\t{suffix}")
    elif kind == "unicode-name":
        return str(tmp / f"résumé-机器人{suffix}")
    elif kind == "dot":
        return str(tmp / ".")
    elif kind == "dotdot":
        return str(tmp / "..")
    elif kind == "trailing-slash":
        return str(out) + "/"
    elif kind == "spaces":
        return str(tmp / f"   {suffix}")
    return str(out)


#: The file each kind of target names, when it names an input.
TARGET_FILES = {
    "spec": "spec", "spec-dotted": "spec", "spec-symlink": "spec", "spec-hardlink": "spec",
    "csv": "csv", "report": "report",
}  # fmt: skip


def _files(scene: dict[str, Path]) -> dict[str, Path]:
    folder = scene["folder"]
    return {
        "path": scene["path"],
        "disk": scene["disk"],
        "csv": folder / "poses.csv",
        "report": scene["report"],
    }


def _temporaries(root: Path) -> list[Path]:
    return [p for p in root.rglob("*") if TEMPORARY_PATTERN.match(p.name)]


def _attack(kind: str, run: Run, tmp: Path) -> None:
    args_template, suffix, reads = run
    with _scene(tmp) as scene, socket.socket(socket.AF_UNIX) as server:
        files = _files(scene)
        spec = files["disk"] if "disk" in reads and "path" not in reads else files["path"]
        before = {name: file.read_bytes() for name, file in files.items()}
        out = _target(kind, suffix, scene, spec, server)
        values = {key: str(value) for key, value in scene.items()} | {"out": out}
        args = [arg.format(**values) for arg in args_template]
        result = invoke(args)
        assert_clean(result, args)
        if currently_in_test_context():
            event(f"{kind}: exit {result.exit_code}")
        assert _temporaries(tmp) == [], "a temporary file was left"
        named = TARGET_FILES.get(kind)
        if named == "spec":
            named = "disk" if spec == files["disk"] else "path"
        for name, file in files.items():  # every input of the run is kept
            if name in reads:
                assert file.read_bytes() == before[name], f"{name} changed"
        writable = kind in WRITABLE or (named is not None and named not in reads)
        if not writable:
            assert result.exit_code == 2, (kind, args, result.stderr)
            return
        if result.exit_code in (0, 1):
            written = Path(os.path.realpath(out))
            assert written.is_file(), (kind, args, result.stderr)
            if suffix == ".json":
                json.loads(written.read_text())  # whole


@fuzz_settings(examples=60)
@given(kind=st.sampled_from(KINDS), run=st.sampled_from(RUNS))
def test_output_paths(kind: str, run: Run, tmp_path_factory: Any) -> None:
    _attack(kind, run, tmp_path_factory.mktemp("outputs"))


@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_of_output_path_for_a_report(kind: str, tmp_path: Path) -> None:
    """Each kind at least once, on the most common output, -o of solve."""
    _attack(kind, RUNS[0], tmp_path)


@pytest.mark.parametrize(
    "pair",
    [("-o", "--map"), ("-o", "--forces"), ("--map", "--plot"), ("--json", "--junit")],
)
def test_two_outputs_on_one_file(pair: tuple[str, str], tmp_path: Path) -> None:
    with _scene(tmp_path) as scene:
        same = str(tmp_path / "same.csv")
        if pair == ("--json", "--junit"):
            args = ["batch", str(scene["folder"]), "--json", same, "--junit", same]
        else:
            spec = scene["disk"] if "--map" in pair else scene["path"]
            args = ["check", str(spec), "--preloads", "1,1,1", pair[0], same, pair[1], same]
            if "-o" in pair:
                args += ["-f", "json"]
        result = invoke(args)
        assert_clean(result, args, allowed=(2,))
        assert "is also" in result.stderr and not Path(same).exists()


# --- a signal while an output is written ----------------------------------------------------


@pytest.mark.skipif(sys.platform != "linux", reason="needs fork-free signal timing of Linux")
def test_ctrl_c_while_a_large_output_is_written(tmp_path: Path) -> None:
    """SIGINT once the temporary file of a large --map exists: exit 130, no map, no temporary
    file, one line at most on stderr (the sampled check: a certificate of the 8e5-pose disk
    would only delay the output, minutes on a loaded machine)."""
    data = copy.deepcopy(BUNDLED_DATA["wei-simaan-2010-disk.yaml"])
    data["task"]["workspace"]["resolution"] = "0.02 mm"  # about 8e5 grid poses
    data["analysis"]["max_poses"] = 10**7
    spec = tmp_path / "disk.yaml"
    spec.write_text(dump(data))
    target = tmp_path / "map.csv"
    process = subprocess.Popen(
        [sys.executable, "-m", "preloadcli", "check", str(spec), "--preloads", "1,1,1"]
        + ["--map", str(target), "--no-certify"],  # the output is what is interrupted
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
    )
    deadline = time.monotonic() + 120
    while not _temporaries(tmp_path) and process.poll() is None:
        assert time.monotonic() < deadline, "the map was never written"
        time.sleep(0.0005)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    if process.returncode == 0:  # finished before the signal arrived: whole, and no leftovers
        assert target.is_file() and _temporaries(tmp_path) == []
        pytest.skip("the map was written before the signal arrived")
    assert process.returncode == 130, err
    assert "Traceback" not in err and len(err.splitlines()) <= 1, err
    assert not target.exists() and _temporaries(tmp_path) == []
