"""The ``mbs-jitter`` command line."""

from __future__ import annotations

import typer

app = typer.Typer(
    name="mbs-jitter",
    help="Spacecraft micro-vibration and pointing-jitter analysis.",
    no_args_is_help=True,
    add_completion=False,
)

from mbs_jitter.cli_model import demo_command, model_command  # noqa: E402

app.command("model")(model_command)
app.command("demo")(demo_command)

# --- sub-command groups of the capabilities (one line each) ---
