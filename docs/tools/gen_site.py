"""The generated pages of the documentation site, written at build time so they cannot drift.

- ``reference/cli.md``: every command's ``--help``, as the command line prints it;
- ``reference/scenario.md``: every key of a scenario file, walked from the validated tables
  (type, default, unit, bounds, source);
- ``reference/api/<package>.md``: one page per package (and per sub-package of
  ``mbs_jitter``), each module rendered from its docstrings by mkdocstrings;
- ``tutorials/<name>.md``: each script of ``docs/tutorials/`` executed, its printed output and
  its figures embedded (:func:`run_tutorial`).

``docs/tools/site_hooks.py`` calls these from the ``mkdocs build`` (``make docs``); the
tutorials run in their short form when ``MBS_JITTER_DOCS_QUICK=1`` (``make test``).
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import types
import typing
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
TUTORIALS = DOCS / "tutorials"
PACKAGES = ("mbs_jitter", "structures", "nastran_io", "mbs_io")

#: sub-packages of ``mbs_jitter`` with a reference page of their own (the rest is on ``mbs_jitter``'s)
MBS_JITTER_SUBPACKAGES = ("budget", "campaign", "cli", "config", "design", "fsm", "hifi", "jobs", "lft", "sadm", "sources",
                          "validation", "viewer")

QUICK_ENV = "MBS_JITTER_DOCS_QUICK"


def quick() -> bool:
    """Whether the tutorials run in their short form (``MBS_JITTER_DOCS_QUICK=1``, as ``make test`` sets)."""
    return os.environ.get(QUICK_ENV, "") not in ("", "0")


# --- the API reference -----------------------------------------------------------------------


def public_modules(package: str) -> list[str]:
    """The public modules of ``package`` from its files (no name component starting with ``_``
    but ``__init__``), package first, sorted."""
    base = ROOT / package
    out = []
    for path in sorted(base.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(p.startswith("_") for p in parts) or "__main__" in rel.parts:
            continue
        out.append(".".join(parts))
    return sorted(set(out), key=lambda m: (m.count(".") > 0, m))


#: options of a module whose docstrings are not yet converted (``extra.not_yet_converted`` of ``mkdocs.yml``);
#: its docstring warnings are dropped by the hook (``site_hooks.NotYetConverted``)
RELAXED = ["      show_docstring_modules: false"]


def module_file(module: str) -> str:
    """The path of ``module``'s source file relative to the repository (as griffe's warnings name it)."""
    path = ROOT / Path(*module.split("."))
    return str((path / "__init__.py" if path.is_dir() else path.with_suffix(".py")).relative_to(ROOT))


def api_pages(not_yet_converted: frozenset[str] = frozenset()) -> dict[str, str]:
    """Page path (under ``reference/api/``) -> markdown: one ``::: module`` block per public module;
    the modules of ``not_yet_converted`` rendered with :data:`RELAXED`."""
    groups: dict[str, list[str]] = {}
    for pkg in PACKAGES:
        for mod in public_modules(pkg):
            parts = mod.split(".")
            key = pkg
            if pkg == "mbs_jitter" and len(parts) > 1 and parts[1] in MBS_JITTER_SUBPACKAGES:
                key = f"mbs_jitter.{parts[1]}"
            groups.setdefault(key, []).append(mod)
    pages = {}
    for key, mods in groups.items():
        lines = [f"# `{key}`", "", "Generated from the docstrings (numpydoc style) at build time.", ""]
        for mod in mods:
            lines += [f"::: {mod}", "    options:", "      heading_level: 2",
                      *(RELAXED if mod in not_yet_converted else []), ""]
        pages[f"reference/api/{key}.md"] = "\n".join(lines)
    return pages


# --- the command line ------------------------------------------------------------------------


def cli_page() -> str:
    """Every command's ``--help``, run through the command line itself (typer's test runner)."""
    from typer.testing import CliRunner

    from mbs_jitter.cli import app

    runner = CliRunner()
    env = {"COLUMNS": "100", "TERMINAL_WIDTH": "100", "NO_COLOR": "1"}

    def help_of(args: list[str]) -> str:
        res = runner.invoke(app, [*args, "--help"], env=env, prog_name="mbs-jitter")
        if res.exit_code != 0:
            raise RuntimeError(f"mbs-jitter {' '.join(args)} --help exited with {res.exit_code}: {res.output}")
        return res.output.rstrip()

    import typer.main

    names = list(typer.main.get_command(app).commands)  # type: ignore[attr-defined]
    lines = ["# Command line", "",
             "Every command's `--help`, generated from the command line itself when the site is built.", "",
             "```text", help_of([]), "```", ""]
    for name in names:
        lines += [f"## `mbs-jitter {name}`", "", "```text", help_of([name]), "```", ""]
    return "\n".join(lines)


# --- the scenario file -----------------------------------------------------------------------


def _type_name(ann: Any) -> str:
    origin = typing.get_origin(ann)
    if origin is typing.Annotated:
        return _type_name(typing.get_args(ann)[0])
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_name(a) for a in typing.get_args(ann))
    if origin is typing.Literal:
        return " or ".join(repr(a) for a in typing.get_args(ann))
    if origin in (list, tuple):
        args = [a for a in typing.get_args(ann) if a is not Ellipsis]
        return f"list of {_type_name(args[0])}" if args else "list"
    if origin is dict:
        return f"table of {_type_name(typing.get_args(ann)[1])}"
    if ann is type(None):
        return "none"
    return getattr(ann, "__name__", str(ann))


def _bounds(info: Any) -> str:
    words = {"ge": ">=", "gt": ">", "le": "<=", "lt": "<"}
    out = []
    for m in info.metadata:
        for attr, sym in words.items():
            v = getattr(m, attr, None)
            if v is not None:
                out.append(f"{sym} {v:.6g}" if isinstance(v, float) else f"{sym} {v}")
    return ", ".join(out) or "-"


def _default(info: Any) -> str:
    from pydantic_core import PydanticUndefined

    if info.default is PydanticUndefined:
        return "(default_factory)" if info.default_factory is not None else "required"
    v = info.default
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, str):
        return repr(v)
    return str(v)


def _models_in(ann: Any) -> list[tuple[str, type]]:
    """The pydantic models a field holds, with the key path suffix they sit under
    (``""`` directly, ``".<name>"`` in a table of them, ``"[]"`` in a list)."""
    from pydantic import BaseModel

    origin = typing.get_origin(ann)
    if origin is typing.Annotated:
        return _models_in(typing.get_args(ann)[0])
    if origin in (typing.Union, types.UnionType):
        return [m for a in typing.get_args(ann) for m in _models_in(a)]
    if origin is dict:
        return [(".<name>" + s, m) for s, m in _models_in(typing.get_args(ann)[1])]
    if origin in (list, tuple):
        return [("[]" + s, m) for a in typing.get_args(ann) if a is not Ellipsis for s, m in _models_in(a)]
    if isinstance(ann, type) and issubclass(ann, BaseModel):
        return [("", ann)]
    return []


#: keys read from the file before the tables are validated (:func:`mbs_jitter.config.sources.read_source_files`
#: replaces them by the CSV file's values): table class -> (key, type, meaning)
FILE_FORM_KEYS = {
    "HarmonicSeries": ("file", "str", "a CSV file of the series (columns h, c and optionally phase_deg), relative "
                       "to the scenario file, with `unit`; replaces the typed-in harmonics and coefficients"),
    "BroadbandSourceConfig": ("file", "str", "a CSV file of the PSD, relative to the scenario file; replaces "
                              "freq_hz and psd"),
}


def scenario_keys() -> list[dict[str, str]]:
    """Every key a scenario file may hold, walked from :class:`mbs_jitter.scenario.Scenario`: key path
    (``<name>`` for a name the file chooses), the table class, type, default, unit, bounds, source
    and meaning. The ``[sources]`` kinds' sub-tables are those of the registry of kinds."""
    from mbs_jitter.config.sources import SOURCE_TABLES, SourcesConfig
    from mbs_jitter.scenario import Scenario
    import mbs_jitter.sources.registry  # noqa: F401  (registers the built-in kinds' tables)

    from numpydoc.docscrape import NumpyDocString

    rows: list[dict[str, str]] = []
    seen: set[tuple[str, type]] = set()

    def documented(model: type) -> dict[str, str]:
        # a field's meaning from its class's docstring (Attributes or Parameters) when its Field has none
        try:
            doc = NumpyDocString(model.__doc__ or "")
        except Exception:  # a docstring numpydoc cannot read: no meanings from it
            return {}
        return {p.name: " ".join(p.desc).strip() for sec in ("Attributes", "Parameters") for p in doc[sec]}

    def walk(model: type, prefix: str) -> None:
        if (prefix, model) in seen:
            return
        seen.add((prefix, model))
        meanings = documented(model)
        if model.__name__ in FILE_FORM_KEYS:
            key, typ, meaning = FILE_FORM_KEYS[model.__name__]
            rows.append({"key": f"{prefix}.{key}", "table": model.__name__, "type": typ, "default": "-", "unit": "-",
                         "bounds": "-", "source": "-", "meaning": meaning})
        for name, info in model.model_fields.items():
            if info.exclude:
                continue  # set by the loader, not read from the file
            if model is SourcesConfig and name == "kind_tables":
                for entry in SOURCE_TABLES.values():
                    walk(entry.config, f"{prefix}.{entry.table}.<name>")
                continue
            key = f"{prefix}.{name}" if prefix else name
            extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
            desc = (info.description or "").rsplit(" [", 1)[0] if extra.get("unit") else (info.description or "")
            desc = desc or meanings.get(name, "")
            rows.append({"key": key, "table": model.__name__, "type": _type_name(info.annotation),
                         "default": _default(info), "unit": str(extra.get("unit", "-")),
                         "bounds": _bounds(info), "source": str(extra.get("source", "-")),
                         "meaning": desc.replace("|", "\\|").replace("\n", " ")})
            for suffix, sub in _models_in(info.annotation):
                walk(sub, key + suffix)

    walk(Scenario, "")
    return rows


def scenario_page() -> str:
    """The scenario file's reference: one table per top-level key."""
    rows = scenario_keys()
    lines = ["# Scenario file", "",
             "Every key a scenario file (TOML) may hold, generated when the site is built from the validated "
             "tables the loader uses (`mbs_jitter.scenario.Scenario` and `mbs_jitter.config`), so it cannot "
             "drift from the code. `<name>` stands for a name the file chooses (an appendage, a wheel, a "
             "source); `[]` for an item of a list. *source* says whether a value comes from the paper "
             "(Sanfedino et al., ESA GNC 2017) or is an assumption of this project; *bounds* are the ones "
             "the loader checks (a value outside is refused, naming the file, key and line). Of a key with "
             "several types, the table class says which alternative it belongs to (e.g. a joint's `type`).",
             "", "The values of the reference case are on [the reference case](../reference-case.md).", ""]
    top = None
    tables = {r["key"].split(".")[0].split("[")[0] for r in rows if "." in r["key"] or "[" in r["key"]}
    for r in rows:
        head = r["key"].split(".")[0].split("[")[0]
        head = head if head in tables else "top-level keys"
        if head != top:
            top = head
            lines += ["", f"## `[{head}]`" if head in tables else "## Top-level keys", "", "| key | table | type | default | unit | bounds | source | meaning |",
                      "|---|---|---|---|---|---|---|---|"]
        cells = [f"`{r['key']}`", r["table"], r["type"].replace("|", "\\|"), r["default"].replace("|", "\\|"),
                 r["unit"], r["bounds"], r["source"], r["meaning"]]
        lines.append("| " + " | ".join(c.replace("\n", " ") for c in cells) + " |")
    return "\n".join(lines) + "\n"


def file_keys(data: dict, prefix: str = "") -> list[str]:
    """The key paths of the values of a parsed TOML file (not of its tables), in the form of
    :func:`scenario_keys` but with the file's own names (``appendages.north_wing.joint.type``);
    list items as ``[]``."""
    out = []
    for k, v in data.items():
        key = f"{prefix}.{k}" if prefix else k
        if not isinstance(v, dict) and not (isinstance(v, list) and v and all(isinstance(x, dict) for x in v)):
            out.append(key)
        if isinstance(v, dict):
            out += file_keys(v, key)
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for x in v:
                out += file_keys(x, key + "[]")
    return out


def key_pattern(key: str) -> re.Pattern:
    """A documented key (with ``<name>``) as a regular expression matching a file's key paths."""
    return re.compile("^" + re.escape(key).replace(re.escape("<name>"), r"[^.\[\]]+") + "$")


# --- the tutorials ---------------------------------------------------------------------------


def cells(source: str) -> list[tuple[str, str]]:
    """A tutorial script split at its ``# %%`` lines into ("markdown" | "code", text) cells; a
    markdown cell is ``# %% [markdown]`` followed by comment lines (``# `` stripped)."""
    out: list[tuple[str, str]] = []
    kind, buf = "code", []
    for line in source.splitlines():
        if line.startswith("# %%"):
            if "".join(buf).strip():
                out.append((kind, "\n".join(buf).strip("\n")))
            kind, buf = ("markdown" if "[markdown]" in line else "code"), []
            continue
        if kind == "markdown":
            buf.append(line[2:] if line.startswith("# ") else line.lstrip("#"))
        else:
            buf.append(line)
    if "".join(buf).strip():
        out.append((kind, "\n".join(buf).strip("\n")))
    return out


def run_tutorial(script: Path, out_dir: Path) -> str:
    """Execute a tutorial script cell by cell, in one namespace, and return its page: the markdown
    cells, each code cell with what it printed and the figures it made (PNG files written to
    ``out_dir``, named after the script). A cell that raises fails the build."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    out_dir.mkdir(parents=True, exist_ok=True)
    shown: list[Figure] = []

    def show(fig: Figure) -> None:
        """Embed ``fig`` (a matplotlib figure made without pyplot) after the current cell."""
        shown.append(fig)

    ns: dict[str, Any] = {"__name__": "__tutorial__", "__file__": str(script), "show": show, "QUICK": quick()}
    lines = []
    n_fig = 0
    for k, (kind, text) in enumerate(cells(script.read_text())):
        if kind == "markdown":
            lines += [text, ""]
            continue
        lines += ["```python", text, "```", ""]
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            try:
                exec(compile(text, f"{script.name} (cell {k + 1})", "exec"), ns)
            except Exception as exc:
                raise RuntimeError(f"tutorial {script.name}, cell {k + 1}: {type(exc).__name__}: {exc}") from exc
        printed = buf.getvalue().rstrip()
        if printed:
            lines += ["```text", printed, "```", ""]
        figs = [plt.figure(n) for n in plt.get_fignums()] + shown
        for fig in figs:
            n_fig += 1
            name = f"{script.stem}_{n_fig}.png"
            fig.savefig(out_dir / name, dpi=90)
            lines += [f"![{script.stem}: figure {n_fig}]({name})", ""]
        plt.close("all")
        shown.clear()
    mode = "short form (`MBS_JITTER_DOCS_QUICK=1`, as `make test` builds it)" if quick() else \
        "full form (`make docs`)"
    lines += ["---", "", f"*This page was produced by running `docs/tutorials/{script.name}` when the site was "
              f"built, in its {mode}.*", ""]
    return "\n".join(lines)


# --- the validation report ---------------------------------------------------------------------

#: the areas of ``mbs-jitter validate`` run by the short build (``make test``): those that take
#: seconds; the full build (``make docs``) runs every area in its ``--quick`` form
QUICK_VALIDATION_AREAS = ("paper", "beam", "plate", "nastran", "sadm", "drive", "wheels", "mirror")


def validation_page(out_dir: Path) -> tuple[str, list[Path]]:
    """The validation report as a page of the site: ``mbs-jitter validate --quick`` run when the
    site is built (in the short build, only :data:`QUICK_VALIDATION_AREAS`), its ``report.md``
    with a line saying which form it is, and the figures it wrote (in ``out_dir``).

    A failing row fails the build: the site never shows a report whose verdict is a failure."""
    from mbs_jitter.jobs.validate import ValidateOptions, run_validate

    only = QUICK_VALIDATION_AREAS if quick() else ()
    result = run_validate(ValidateOptions(out_dir=out_dir / "validation", quick=True, only=only))
    failed = [r for r in result.rows if r.failed]
    if failed:
        raise RuntimeError(f"mbs-jitter validate: {len(failed)} row(s) fail: "
                           + "; ".join(f"{r.area}: {r.compared}" for r in failed[:5]))
    report = (out_dir / "validation" / "report.md").read_text()
    form = (f"the areas {', '.join(only)} of `mbs-jitter validate --quick` (the short build of `make test`; "
            "`make docs` runs every area)" if only else "`mbs-jitter validate --quick`, every area (`make docs`)")
    head = (f"*This report was produced by running {form} when the site was built; `mbs-jitter validate` "
            "without `--quick` runs the full cases.*\n\n")
    pngs = sorted((out_dir / "validation").glob("*.png"))
    title, sep, rest = report.partition("\n")
    if title.startswith("# "):  # the line goes under the report's title
        return f"{title}\n\n{head}{rest.lstrip()}", pngs
    return head + report, pngs
