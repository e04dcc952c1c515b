"""mkdocs hooks of the documentation site: the generated pages (:mod:`gen_site`) added to the build.

The command line, scenario and API references are generated from the code; the tutorials of
``docs/tutorials/`` are executed and their pages, printed numbers and figures are this build's.
Everything generated is written to a temporary folder of this build, added to the site and
removed when the build ends (two builds at once do not share it).
"""

from __future__ import annotations

import logging
import tempfile
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import gen_site  # noqa: E402

from mkdocs.structure.files import File  # noqa: E402

_GEN: list[tempfile.TemporaryDirectory] = []


class NotYetConverted(logging.Filter):
    """Drops griffe's docstring warnings on the modules of ``extra.not_yet_converted`` (``mkdocs.yml``),
    so that the strict build fails on a docstring warning of any other module."""

    def __init__(self, modules):
        super().__init__()
        self.files = tuple(f"griffe: {gen_site.module_file(m)}:" for m in modules)

    def filter(self, record: logging.LogRecord) -> bool:
        msg = record.getMessage()
        return not (record.levelno == logging.WARNING and msg.startswith(self.files))


def on_config(config):
    flt = NotYetConverted(config.extra.get("not_yet_converted", ()))
    for handler in logging.getLogger("mkdocs").handlers:
        for old in [f for f in handler.filters if isinstance(f, NotYetConverted)]:
            handler.removeFilter(old)
        handler.addFilter(flt)
    return config


def _add(files, config, uri: str, path: Path) -> None:
    old = files.get_file_from_path(uri)
    if old is not None:
        files.remove(old)
    files.append(File.generated(config, uri, abs_src_path=str(path)))


def on_files(files, config):
    _GEN.append(tempfile.TemporaryDirectory(prefix="mbs-jitter-docs-"))
    GEN = Path(_GEN[-1].name)
    pages = {"reference/cli.md": gen_site.cli_page(), "reference/scenario.md": gen_site.scenario_page(),
             **gen_site.api_pages(frozenset(config.extra.get("not_yet_converted", ())))}
    for script in sorted(gen_site.TUTORIALS.glob("*.py")):
        t0 = time.perf_counter()
        pages[f"tutorials/{script.stem}.md"] = gen_site.run_tutorial(script, GEN / "tutorials")
        print(f"tutorial {script.name}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    for uri, text in pages.items():
        path = GEN / uri
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        _add(files, config, uri, path)
    for png in sorted((GEN / "tutorials").glob("*.png")):
        _add(files, config, f"tutorials/{png.name}", png)
    t0 = time.perf_counter()
    text, pngs = gen_site.validation_page(GEN)
    print(f"validation report: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    (GEN / "validation.md").write_text(text)
    _add(files, config, "validation.md", GEN / "validation.md")
    for png in pngs:
        _add(files, config, png.name, png)
    return files


def on_post_build(config):
    while _GEN:
        _GEN.pop().cleanup()


def on_build_error(error):
    on_post_build(None)
