"""A real Dask cluster (a scheduler and two worker processes on 127.0.0.1): the same results,
byte for byte, as the local workers; a worker killed mid-sweep loses no design; and without
dask, ``--scheduler`` says how to install it."""

from __future__ import annotations

import json
import os
import signal
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.runs.executors import Execution
from preloadcli.runs.sweep import run_sweep
from preloadcli.spec import load_spec
from tests.conftest import SPECS

runner = CliRunner()
PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
#: A small sweep of the paper's robot: 3 x 3 designs, one of them out of reach (25 mm legs).
VARY = ["--vary", "robot.leg_length=25mm,50mm,70mm", "--vary", "springs.stiffness=0.5..2N*m/rad:3"]


@pytest.fixture(scope="module")
def cluster() -> Iterator[Any]:
    """``LocalCluster(n_workers=2, processes=True)``: a scheduler and two worker processes."""
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=":0",  # any free port: another cluster may hold 8787
    ) as local:
        yield local


def _sweep_json(arguments: list[str]) -> str:
    result = runner.invoke(
        app, ["sweep", str(PATH_SPEC), *VARY, "--method", "robust", "--format", "json", *arguments]
    )
    assert result.exit_code == 0, result.stderr
    return result.stdout


def test_a_dask_cluster_gives_byte_identical_results(cluster: Any, tmp_path: Path) -> None:
    """The sweep's JSON on the cluster and on two local workers; the batch's JSON (apart from
    its run times) on the cluster and in this process."""
    on_cluster = _sweep_json(["--scheduler", cluster.scheduler_address])
    assert on_cluster == _sweep_json(["--jobs", "2"])
    rows = json.loads(on_cluster)["rows"]
    assert [row["failure"] for row in rows[:3]] == ["unreachable"] * 3
    assert all(row["passed"] for row in rows[3:])
    documents = []
    for arguments in (["--scheduler", cluster.scheduler_address], ["--jobs", "1"]):
        target = tmp_path / f"batch-{len(documents)}.json"
        specs = [str(PATH_SPEC), str(SPECS / "wei-simaan-2010-circle-2mm.yaml")]
        result = runner.invoke(app, ["batch", *specs, "--json", str(target), *arguments])
        assert result.exit_code == 0, result.stderr
        document = json.loads(target.read_text())
        document.pop("run")
        documents.append(document)
    assert documents[0] == documents[1]


def test_a_worker_killed_mid_sweep_loses_no_design(cluster: Any) -> None:
    """SIGKILL one of the two workers as the first design comes back: the scheduler runs its
    designs again on the other (and on the worker its nanny restarts); every design is there,
    equal to the sweep in this process."""
    from dask.distributed import Client

    loaded = load_spec(PATH_SPEC)
    vary = {"robot.leg_length": "45mm..70mm:4", "springs.stiffness": "0.5..2N*m/rad:2"}
    with Client(cluster.scheduler_address, set_as_default=False) as client:
        pids = sorted(client.run(os.getpid).values())
    assert len(pids) == 2
    killed: list[int] = []

    def kill_one(index: int, outcome: Any) -> None:
        if not killed:
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])

    execution = Execution(scheduler=cluster.scheduler_address)
    on_cluster = run_sweep(loaded, vary, method="robust", execution=execution, progress=kill_one)
    here = run_sweep(loaded, vary, method="robust", execution=Execution(jobs=1))
    assert killed and on_cluster.complete
    assert [d.index for d in on_cluster.designs] == list(range(8))
    assert on_cluster.designs == here.designs


def test_without_dask_the_scheduler_option_says_how_to_install_it(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # import fails as if missing
    result = runner.invoke(
        app, ["sweep", str(PATH_SPEC), *VARY, "--scheduler", "tcp://127.0.0.1:8786"]
    )
    assert result.exit_code == 2
    assert result.stderr.startswith("error: --scheduler 'tcp://127.0.0.1:8786': needs dask")
    assert "pip install 'preloadcli[dask]'" in result.stderr
    result = runner.invoke(app, ["batch", str(PATH_SPEC), "--scheduler", "tcp://127.0.0.1:8786"])
    assert result.exit_code == 2 and "preloadcli[dask]" in result.stderr
