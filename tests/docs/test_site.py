"""The documentation site's generated pages: they list what the code holds, and a page in the browser.

``docs/tools/gen_site.py`` writes the command line, scenario file and API references and runs
the tutorials when ``mkdocs build`` runs (``make docs``; ``make test`` builds it strictly with the
tutorials in their short form before the tests).
"""

from __future__ import annotations

import logging
import shutil
import sys
import tempfile
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "docs" / "tools"))
import gen_site  # noqa: E402

sys.path.pop(0)


def _scenario_files() -> list[Path]:
    return [ROOT / "mbs_jitter" / "data" / "reference.toml", *sorted((ROOT / "examples").glob("*.toml"))]


@pytest.mark.parametrize("path", _scenario_files(), ids=lambda p: p.name)
def test_scenario_reference_lists_every_key_of_the_shipped_files(path):
    # every key path of the reference case and of the examples matches a documented key
    documented = [gen_site.key_pattern(r["key"]) for r in gen_site.scenario_keys()]
    keys = gen_site.file_keys(tomllib.loads(path.read_text()))
    assert len(keys) > 10
    missing = [k for k in keys if not any(p.match(k) for p in documented)]
    assert not missing, missing


def test_scenario_reference_rows_are_the_tables_fields():
    # one row per field of the [sadm] table, with the field's unit, source and bounds
    from mbs_jitter.config import SadmConfig

    rows = {r["key"]: r for r in gen_site.scenario_keys()}
    for name, info in SadmConfig.model_fields.items():
        row = rows[f"sadm.{name}"]
        assert row["unit"] == info.json_schema_extra["unit"], name
        assert row["source"] == info.json_schema_extra["source"], name
    # mu: ge=1 in the table (mbs_jitter/config/sadm.py) -> shown as a bound
    assert ">= 1" in rows["sadm.mu"]["bounds"]
    # a key no table has is not matched
    assert not any(gen_site.key_pattern(r["key"]).match("sadm.no_such_key") for r in rows.values())


def test_cli_reference_has_every_command_and_option():
    # every command registered on the app, and each of its options, is on the page
    import typer.main

    from mbs_jitter.cli import app

    page = gen_site.cli_page()
    group = typer.main.get_command(app)
    for name, cmd in group.commands.items():
        assert f"## `mbs-jitter {name}`" in page, name
        for param in cmd.params:
            for opt in param.opts:
                if opt.startswith("--"):
                    assert opt in page, (name, opt)


def test_api_reference_covers_every_public_module():
    # the modules the numpydoc test walks (imported, tests/api_docs.py) are the ones the pages render
    sys.path.insert(0, str(ROOT / "tests"))
    try:
        from api_docs import public_modules
    finally:
        sys.path.pop(0)
    pages = gen_site.api_pages()
    rendered = {line[4:] for text in pages.values() for line in text.splitlines() if line.startswith("::: ")}
    assert rendered == set(public_modules(gen_site.PACKAGES))
    # every page is in the site's navigation (mkdocs.yml)
    nav = (ROOT / "mkdocs.yml").read_text()
    assert all(f": {uri}" in nav for uri in pages), sorted(pages)


def test_tutorial_runner_embeds_output_and_figures(tmp_path):
    script = tmp_path / "demo_tutorial.py"
    script.write_text("# %% [markdown]\n# # Title\n# Some text.\n\n# %%\nx = 6 * 7\nprint('x =', x)\n\n"
                      "# %%\nimport matplotlib.pyplot as plt\nplt.plot([0, 1], [x, 0])\n")
    page = gen_site.run_tutorial(script, tmp_path / "out")
    assert page.startswith("# Title\nSome text.")
    assert "```text\nx = 42\n```" in page                 # 6 * 7, printed by the run
    assert "![demo_tutorial: figure 1](demo_tutorial_1.png)" in page
    assert (tmp_path / "out" / "demo_tutorial_1.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_failing_tutorial_fails_the_build(tmp_path):
    script = tmp_path / "broken.py"
    script.write_text("# %%\nprint('ok')\n# %%\n1 / 0\n")
    with pytest.raises(RuntimeError, match=r"broken.py, cell 2: ZeroDivisionError"):
        gen_site.run_tutorial(script, tmp_path / "out")


def test_only_the_listed_modules_have_their_docstring_warnings_dropped():
    sys.path.insert(0, str(ROOT / "docs" / "tools"))
    try:
        import site_hooks
    finally:
        sys.path.pop(0)
    flt = site_hooks.NotYetConverted(["mbs_jitter.budget.study", "mbs_jitter.fsm"])

    def record(msg, level=logging.WARNING):
        return logging.LogRecord("mkdocs.plugins.griffe", level, __file__, 1, msg, None, None)

    assert not flt.filter(record("griffe: mbs_jitter/budget/study.py:308: No types"))
    assert not flt.filter(record("griffe: mbs_jitter/fsm/__init__.py:3: x"))
    assert flt.filter(record("griffe: mbs_jitter/budget/closed_loop.py:10: No types"))   # not listed
    assert flt.filter(record("griffe: mbs_jitter/fsm/correction.py:213: x"))            # only the package's file
    assert flt.filter(record("griffe: mbs_jitter/budget/study.py:308: x", logging.ERROR))


# --- one page in the real browser ----------------------------------------------------------

CHROMIUM, CHROMEDRIVER = "chromium", "chromedriver"


@pytest.fixture(scope="module")
def built_site():
    """The site as ``make docs-quick`` (run by ``make test`` before the tests) or ``make docs`` built it."""
    site = ROOT / "site"
    if not (site / "tutorials" / "fast_steering_mirror.html").is_file():
        pytest.skip("the site is not built: run `make docs-quick` (make test does) or `make docs` first")
    return site


@pytest.mark.browser
def test_tutorial_page_in_the_browser(built_site):
    missing = [p for p in (CHROMIUM, CHROMEDRIVER) if shutil.which(p) is None]
    if missing:
        pytest.skip(f"browser test needs Debian's chromium and chromium-driver; missing {missing} "
                    "(install them with `make system-deps` as root)")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1200,900"):
        opts.add_argument(flag)
    profile = tempfile.mkdtemp(prefix="mbs-site-chromium-")
    opts.add_argument(f"--user-data-dir={profile}")
    opts.binary_location = shutil.which(CHROMIUM)
    driver = webdriver.Chrome(service=Service(shutil.which(CHROMEDRIVER)), options=opts)
    try:
        driver.get((built_site / "tutorials" / "fast_steering_mirror.html").as_uri())
        assert driver.find_element("css selector", "article h1").text.startswith("The fast steering mirror")
        # the Bode/Nichols figure of this build is loaded (a decoded image with a width)
        width = driver.execute_script(
            "var i = document.querySelector('article img[src=\"fast_steering_mirror_1.png\"]');"
            "return i && i.complete ? i.naturalWidth : 0;")
        assert width > 100
        # the navigation holds the sections of the site
        nav = driver.find_element("css selector", "nav.md-nav--primary").get_attribute("textContent")
        for section in ("Tutorials", "Theory", "Reference", "Validation"):
            assert section in nav, section
        # the run's design table is printed on the page (phase margins of at least 45 deg)
        assert "PM [deg]" in driver.find_element("css selector", "article").text
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def test_the_validation_page_is_the_report_of_a_run(tmp_path, monkeypatch):
    # the site's validation page is what `mbs-jitter validate --quick` wrote in that build: its
    # title, the form it was run in, and as many rows as the run's validation.json holds
    import json

    monkeypatch.setenv(gen_site.QUICK_ENV, "1")
    text, pngs = gen_site.validation_page(tmp_path)
    record = json.loads((tmp_path / "validation" / "validation.json").read_text())
    assert text.startswith("# ") and "when the site was built" in text.split("\n", 3)[2]
    assert [a["area"] for a in record["areas"]] and record["passed"] is True and "Verdict: PASS" in text
    n_rows = sum(len(a["rows"]) for a in record["areas"])
    assert f"{n_rows} rows" in text
    assert all(p.is_file() and p.suffix == ".png" for p in pngs)


def test_a_failing_validation_row_fails_the_build(tmp_path, monkeypatch):
    # a report whose verdict is a failure never becomes a page: the build stops, naming the row
    import mbs_jitter.jobs.validate as job
    from mbs_jitter.validation.rows import Row

    real = job.run_validate

    def failing(options, **kw):
        res = real(job.ValidateOptions(out_dir=options.out_dir, quick=True, only=("beam",)), **kw)
        row = res.cases[0].rows[0]
        bad = Row(**{**{f: getattr(row, f) for f in row.__dataclass_fields__}, "status": "fail"})
        case = res.cases[0]
        return type(res)(**{**{f: getattr(res, f) for f in res.__dataclass_fields__},
                            "cases": (type(case)(**{**{f: getattr(case, f) for f in case.__dataclass_fields__},
                                                    "rows": (bad, *case.rows[1:])}),)})

    monkeypatch.setattr(job, "run_validate", failing)
    with pytest.raises(RuntimeError, match=r"1 row\(s\) fail: "):
        gen_site.validation_page(tmp_path)
