"""The ``mbs-jitter`` command line."""

from __future__ import annotations

import typer

app = typer.Typer(
    name="mbs-jitter",
    help="Spacecraft micro-vibration and pointing-jitter analysis.",
    no_args_is_help=True,
    add_completion=False,
)

# --- sub-command groups of the capabilities (one line each) ---
