"""Where a command's files are written and checked: by its job, through its package, never by the command line.

The jobs' options check an output path when they are made (before any work) and the job writes
through its package's writer (``budget.report``, ``sadm.report``, ``lft.report``, ``fsm.report``,
``plotting.write_singular_values``, ``viewer.meshcat_adapter.write_html``); the command line
parses, calls the job and formats. The budget's folder is checked once, by ``mbs_io.claim_folder``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from typer.testing import CliRunner

import mbs_jitter
from mbs_io import OutputPathError

ROOT = Path(mbs_jitter.__file__).resolve().parent.parent
CLI = ROOT / "mbs_jitter" / "cli"
#: writers of files: a command line module that calls one writes a file itself
WRITERS = {"write_report", "save_figure", "savefig", "write_html", "write_text", "write_json", "write_netcdf", "write_bytes"}


def _options():
    from mbs_jitter.jobs.lft import LftOptions
    from mbs_jitter.jobs.model import ModelOptions
    from mbs_jitter.jobs.sadm import SadmOptions
    from mbs_jitter.jobs.view import ViewOptions

    return [(SadmOptions, "plot_dir", "--plot", "/proc/mbs-jitter-test/figs"),
            (ModelOptions, "plot", "--plot", "/proc/mbs-jitter-test.png"),
            (LftOptions, "plot", "--plot", "/proc/mbs-jitter-test.png"),
            (LftOptions, "mu_plot", "--mu-plot", "/proc/mbs-jitter-test-mu.png"),
            (ViewOptions, "html", "--html", "/proc/mbs-jitter-test.html")]


@pytest.mark.parametrize("index", range(5))
def test_an_output_path_is_refused_when_the_options_are_made(index):
    cls, field, option, path = _options()[index]
    with pytest.raises(OutputPathError) as err:
        cls(**{field: Path(path)})
    assert str(err.value) == f"{option} {path}: cannot write under /proc"


def test_an_output_path_asks_for_its_figure_data(tmp_path):
    from mbs_jitter.jobs.lft import LftOptions
    from mbs_jitter.jobs.model import ModelOptions
    from mbs_jitter.jobs.sadm import SadmOptions

    assert SadmOptions(plot_dir=tmp_path / "figs").figures is True
    assert SadmOptions().figures is False
    assert ModelOptions(plot=tmp_path / "m.png").singular_values is True
    assert LftOptions(plot=tmp_path / "e.png").envelope is True
    assert LftOptions(mu_plot=tmp_path / "mu.png").envelope is False   # the mu figure needs no envelope
    # nothing is created by the check
    assert list(tmp_path.iterdir()) == []


def _calls_and_imports(path: Path) -> tuple[set[str], set[str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names, modules = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            names.add(f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", ""))
        elif isinstance(node, ast.ImportFrom) and node.module:
            modules.add(node.module)
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.Import):
            modules.update(a.name for a in node.names)
    return names, modules


@pytest.mark.parametrize("name", sorted(p.name for p in CLI.glob("*.py")))
def test_the_command_line_writes_no_file(name):
    names, _ = _calls_and_imports(CLI / name)
    assert not names & WRITERS, f"cli/{name} writes a file itself: {sorted(names & WRITERS)}"


def test_the_budget_command_formats_through_its_result():
    _, modules = _calls_and_imports(CLI / "budget.py")
    assert not any(m == "mbs_jitter.budget" or m.startswith("mbs_jitter.budget.") for m in modules), modules
    assert "mbs_io" not in modules


def test_no_pyplot_and_no_backend_in_the_library():
    found = []
    for package in ("mbs_jitter", "structures", "nastran_io", "mbs_io"):
        for path in sorted((ROOT / package).rglob("*.py")):
            _, modules = _calls_and_imports(path)
            text = path.read_text(encoding="utf-8")
            if "matplotlib.pyplot" in modules or "from matplotlib import pyplot" in text or "matplotlib.use(" in text:
                found.append(str(path.relative_to(ROOT)))
    assert found == []


def test_the_budget_folder_is_checked_once(monkeypatch, tmp_path):
    import mbs_io
    import mbs_jitter.budget.study as study
    from mbs_jitter.cli import app

    seen = []
    check = mbs_io.check_output

    def counting(path, **kwargs):
        seen.append((Path(path), kwargs.get("kind"), kwargs.get("option")))
        return check(path, **kwargs)

    class Stop(Exception):
        pass

    def no_sweep(*args, **kwargs):
        raise Stop("the sweep would start here")

    monkeypatch.setattr(mbs_io, "check_output", counting)
    monkeypatch.setattr(study, "run_sweep", no_sweep)
    out = tmp_path / "report"
    res = CliRunner().invoke(app, ["budget", "--mu", "4", "--duration-s", "0.6", "--settle-s", "0.1", "--out", str(out)])
    assert isinstance(res.exception, Stop), (res.output, res.exception)
    # once, by claim_folder, which also took the folder (its manifest written, marked incomplete)
    assert seen == [(out, "dir", "--out")]
    assert (out / mbs_io.MANIFEST_NAME).is_file()
    mbs_io.release_folder(out)
