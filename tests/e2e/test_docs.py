"""Issue 23, items 24-26: the README is a newcomer's page, and what the docs claim holds.

Each test checks one claim of the README or a docs/ page against the code or a cheap run: the
README's length, sections and its two commands (the test command is the one ``.ci/run`` runs);
every figure the docs show is listed with the command that draws it, and that command writes it;
numbers quoted from runs are computed again; stale claims of issue 23 are gone; the ``slow``
marker is deselected by default. The expensive quoted figures are ``slow`` tests
(``python -m pytest -m slow``).
"""

from __future__ import annotations

import re
import shlex
import tomllib
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli import api
from preloadcli.analysis.certification import sample_tolerances
from preloadcli.cli import app
from preloadcli.spec import spec_from_dict
from tests.conftest import ROOT, SPECS

runner = CliRunner()
README = ROOT / "README.md"
DOCS = sorted((ROOT / "docs").glob("*.md"))
PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
#: The README's two commands, character for character.
MAIN_JOB = (
    "python3 -m venv .venv && .venv/bin/pip install . && "
    ".venv/bin/preload solve specs/wei-simaan-2010-path.yaml"
)
TEST_JOB = "python3 -m venv .venv && .venv/bin/pip install '.[test]' && .venv/bin/python -m pytest"


def _text(path: Path) -> str:
    return path.read_text(encoding="utf-8")


def _all_docs() -> list[Path]:
    return [README, *DOCS]


def test_the_readme_is_a_newcomers_page() -> None:
    """Under 250 lines: what it is, the two commands, a tour with one figure, the bundled
    robots (the issues' "README's robots section"), the commands table, where to read more;
    every topic page it names exists."""
    text = _text(README)
    assert len(text.splitlines()) < 250
    headings = re.findall(r"^## (.+)$", text, flags=re.MULTILINE)
    assert headings == [
        "Two commands",
        "A five-minute tour",
        "Bundled robots",
        "Commands",
        "Where to read more",
    ]
    assert len(re.findall(r"!\[", text)) == 1
    for page in (
        "usage",
        "spec",
        "certification",
        "robots",
        "figures",
        "sweeps",
        "paper",
        "benchmarks",
        "reliability",
        "api",
        "interface",
    ):
        assert f"(docs/{page}.md)" in text
        assert (ROOT / "docs" / f"{page}.md").is_file()


def test_the_readme_keeps_its_two_commands_and_ci_runs_the_test_one() -> None:
    text = _text(README)
    assert f"```sh\n{MAIN_JOB}\n```" in text
    assert f"```sh\n{TEST_JOB}\n```" in text
    ci = _text(ROOT / ".ci" / "run")
    # the same command, pip quiet; in a fresh environment that CI installs itself
    assert TEST_JOB in ci.replace("pip install -q ", "pip install ") and "rm -rf .venv" in ci


def test_every_relative_link_of_the_docs_resolves() -> None:
    for document in _all_docs():
        for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", _text(document)):
            if "://" not in target:
                assert (document.parent / target).exists(), f"{document.name}: {target}"


def _figure_table() -> dict[str, str]:
    """docs/figures.md's table of the docs' figures: file (from the top folder) -> command."""
    text = _text(ROOT / "docs" / "figures.md")
    rows = re.findall(r"^\| `(docs/figures/[^`]+)` \| `(preload [^`]+)` \|$", text, re.MULTILINE)
    return dict(rows)


def test_every_figure_of_the_docs_is_listed_with_its_command() -> None:
    """Each image the README and docs/ show is a file of docs/figures/ listed in docs/figures.md
    with the command that draws it, and that command writes into the image's folder."""
    table = _figure_table()
    assert table
    shown = set()
    for document in _all_docs():
        for target in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", _text(document)):
            path = (document.parent / target).resolve().relative_to(ROOT).as_posix()
            shown.add(path)
    assert shown and shown <= set(table), shown - set(table)
    for figure, command in table.items():
        assert (ROOT / figure).is_file(), figure
        words = shlex.split(command)
        folder = words[words.index("--plot") + 1]
        assert Path(figure).parent.as_posix() == folder
        assert Path(figure).stem.startswith(words[1] + "-")


def test_each_figure_command_runs_and_draws_its_figures(tmp_path: Path) -> None:
    """Each command of the table, run into a temporary folder, writes the figures listed for it
    (the disk on a coarser grid and without the certificate, to keep this fast; the figure
    kinds themselves are tested in tests/reports/test_plots.py and
    tests/reports/test_figure_contents.py)."""
    pytest.importorskip("matplotlib")
    by_command: dict[str, list[str]] = {}
    for figure, command in _figure_table().items():
        by_command.setdefault(command, []).append(Path(figure).name)
    for index, (command, names) in enumerate(by_command.items()):
        words = shlex.split(command)[1:]
        folder = tmp_path / f"run{index}"
        words[words.index("--plot") + 1] = str(folder)
        spec = ROOT / words[1]
        assert spec.is_file(), command
        if "disk" in spec.name:
            data = yaml.safe_load(_text(spec))
            data["task"]["workspace"].update(resolution="2.5 mm", boundary_samples=60)
            coarse = tmp_path / spec.name
            coarse.write_text(yaml.safe_dump(data), encoding="utf-8")
            words[1] = str(coarse)
            words.append("--no-certify")
            names = [name for name in names if not name.endswith("-certificate.png")]
        else:
            words[1] = str(spec)
        result = runner.invoke(app, words)
        assert result.exit_code == 0, (command, result.stderr)
        for name in names:
            assert (folder / name).is_file(), (command, name)


def test_the_tours_numbers_are_those_of_the_runs() -> None:
    """The README's tour quotes the paper method's preloads and least force, the robust
    (certified) preloads and the energy saved; computed again here."""
    text = _text(README)
    loaded = api.load_spec(PATH_SPEC)
    paper = api.solve(loaded)
    assert ", ".join(f"{v:.6f}" for v in paper.preloads) in text
    assert f"({min(paper.min_actuator_force):.4f} N, well above" in text
    robust = api.solve(loaded, method="robust")
    assert robust.passed and robust.certificate is not None
    assert "gives " + ", ".join(f"{v:.6f}" for v in robust.preloads) + " N m" in text
    saved = 1 - robust.energy / paper.energy
    assert f"{100 * saved:.0f} % less spring energy" in text


def _toleranced_path() -> dict[str, object]:
    data = yaml.safe_load(_text(PATH_SPEC))
    data["method"] = "robust"
    data["tolerances"] = {"springs": {"stiffness": "10 %"}}
    return data


def test_the_nominal_design_fails_in_the_quoted_share_of_manufactured_robots() -> None:
    """docs/certification.md: the nominal certified robust design has backlash in N of 1000
    robots drawn within +-10 % spring rates (seed 0, check --tolerance-samples 1000)."""
    text = _text(ROOT / "docs" / "certification.md")
    found = re.search(r"has backlash in (\d+) of them", text)
    assert found is not None
    quoted = int(found.group(1))
    data = _toleranced_path()
    nominal_data = dict(data)
    nominal_data.pop("tolerances")
    nominal = api.solve(spec_from_dict(nominal_data))
    loaded = spec_from_dict(data)
    robots = sample_tolerances(
        loaded, np.asarray(nominal.preloads), np.asarray(nominal.home_pose), 1000, seed=0
    )
    assert robots.failing == quoted


@pytest.mark.slow
def test_the_toleranced_design_needs_the_quoted_preloads_and_survives_1000_robots() -> None:
    """docs/certification.md: with +-10 % spring rates the certified design needs preloads
    0.495, 0.694, 0.877 N m, and no robot of 1000 drawn within the tolerance has backlash."""
    text = _text(ROOT / "docs" / "certification.md")
    loaded = spec_from_dict(_toleranced_path())
    designed = api.solve(loaded)
    assert designed.passed
    assert "need preloads " + ", ".join(f"{v:.3f}" for v in designed.preloads) in text.replace(
        "\n", " "
    )
    robots = sample_tolerances(
        loaded, np.asarray(designed.preloads), np.asarray(designed.home_pose), 1000, seed=0
    )
    assert robots.failing == 0
    assert "show no backlash" in text


def test_stale_claims_are_gone() -> None:
    """Issue 23, item 25: each claim found stale is corrected or gone."""
    docs = "\n".join(_text(path) for path in _all_docs())
    assert "about 40 s" not in docs  # the reliability suites' time
    assert not re.search(r"\b685 of\b", docs)  # 670 of 1000, measured again above
    assert not re.search(r"preload-vs-radius[^.]*always", docs)
    description = tomllib.loads(_text(ROOT / "pyproject.toml"))["project"]["description"]
    assert "3-PRR" not in description or "3-RRR" in description
    template = _text(ROOT / "preloadcli" / "templates" / "spec.yaml")
    first = " ".join(line.lstrip("# ") for line in template[: template.index("\n\n")].splitlines())
    assert "with its optional blocks commented out, it solves" in first
    assert "with the tolerances block uncommented" in first


def test_a_revolute_actuator_stiffness_is_printed_in_n_m_per_rad() -> None:
    """The CHANGELOG's 3-RRR stiffness unit: K_P of a 3-RRR is in N m/rad in the text report
    (it read "K_P = 50 N/m" for 50 N m/rad); a 3-PRR's stays N/m."""
    from preloadcli.reports.markdown import headline_lines

    data = yaml.safe_load(_text(SPECS / "3rrr.yaml"))
    data["actuators"]["stiffness"] = "50 N*m/rad"
    lines = " ".join(headline_lines(api.stiffness(spec_from_dict(data))))
    assert "K_P = 50 N m/rad" in lines and "N/m, K_S" not in lines
    prr = api.load_spec(SPECS / "wei-simaan-2010-stiffness.yaml")
    paper = " ".join(headline_lines(api.stiffness(prr)))
    assert re.search(r"K_P = [0-9.e+]+ N/m, K_S", paper)


def test_slow_tests_are_deselected_by_default_and_the_docs_say_how_to_run_them() -> None:
    """Item 26: the marker's declaration is true (addopts deselects it), and the README says
    how long the suite takes and how to run the slow tests."""
    options = tomllib.loads(_text(ROOT / "pyproject.toml"))["tool"]["pytest"]["ini_options"]
    assert '-m "not slow"' in options["addopts"]
    assert any(m.startswith("slow:") and "deselected by default" in m for m in options["markers"])
    readme = _text(README)
    assert "-m slow" in readme
    minutes = re.search(r"The suite takes about (\d+) minutes", readme)
    assert minutes is not None
    reliability = _text(ROOT / "docs" / "reliability.md")
    assert f"about {minutes.group(1)} minutes" in reliability
