"""What the commands share: one-line errors with exit 2 (a bug exits 1), JSON on stdout, scenario loading, lists.

Imports nothing heavy at module level: ``mbs-jitter --help`` must start at once.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any, NoReturn

import typer

__all__ = ["fail", "print_json", "load_scenario_or_fail", "parse_list", "run_job"]


def fail(message: str, code: int = 2) -> NoReturn:
    """Print ``error: <message>`` on stderr and exit with ``code`` (2: bad input)."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


def print_json(obj: Any) -> None:
    """Write ``obj`` (plain data or a result with ``to_dict()``) as JSON on stdout."""
    from mbs_io import dumps

    sys.stdout.write(dumps(obj) + "\n")


def load_scenario_or_fail(path: Path | None):
    """The validated :class:`~mbs_jitter.scenario.Scenario` of ``path`` (the reference case when None).

    Any problem of the file (missing, not text, not TOML, invalid values) ends the command
    with exit 2 and the loader's message naming the file, key and line.
    """
    from mbs_jitter.errors import ScenarioError
    from mbs_jitter.scenario import load_scenario

    try:
        return load_scenario(path)
    except ScenarioError as exc:
        fail(str(exc))


def parse_list(text: str | None, kind: type, option: str) -> list | None:
    """A comma-separated list of ``kind`` values, or None when ``text`` is None; exit 2 naming ``option``.

    At most :data:`~mbs_jitter.config.limits.MAX_LIST_ENTRIES` entries, each given once (a repeated
    entry would run the same case twice): checked before any value is used.
    """
    from mbs_jitter.config.limits import MAX_LIST_ENTRIES

    if text is None:
        return None
    tokens = [x.strip() for x in text.split(",") if x.strip()]
    if len(tokens) > MAX_LIST_ENTRIES:
        fail(f"{option} has {len(tokens)} entries: at most {MAX_LIST_ENTRIES}")
    try:
        vals = [kind(x) for x in tokens]
    except ValueError:
        fail(f"{option} must be a comma-separated list of {kind.__name__}s, got {text!r}")
    if not vals:
        fail(f"{option} is empty: give a comma-separated list of {kind.__name__}s")
    for j, v in enumerate(vals):
        if v in vals[:j]:
            fail(f"{option} repeats {tokens[j]}: give each entry once")
    return vals


def run_job(job, *args: Any, **kwargs: Any) -> Any:
    """Call ``job``: bad input and a failed run end the command with exit 2 and one line; a bug exits 1.

    * an input error (:data:`mbs_jitter.errors.INPUT_ERRORS`: the project's own, those of
      ``structures`` and ``nastran_io``, a path that cannot be written or read): exit 2,
      ``error: <message>``;
    * a :class:`~mbs_jitter.errors.SimulationError` (the run diverged, a solver did not converge):
      exit 2, ``error: the run failed, not the input: <message>``;
    * anything else (``numpy.linalg.LinAlgError``, a shape error, a ``KeyError``, a bare
      ``ValueError``) is a bug: it is not caught, so Python prints its traceback and the command
      exits with status 1.
    """
    from mbs_jitter.errors import INPUT_ERRORS, SimulationError

    try:
        return job(*args, **kwargs)
    except INPUT_ERRORS as exc:
        fail(str(exc))
    except SimulationError as exc:
        fail(f"the run failed, not the input: {exc}")
