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
from mbs_jitter.cli_sadm import app as sadm_app; app.add_typer(sadm_app, name="sadm")  # noqa: E402,E702
from mbs_jitter.cli_nastran import nastran_app; app.add_typer(nastran_app, name="nastran")  # noqa: E402,E702
from mbs_jitter.cli_fsm import app as fsm_app; app.add_typer(fsm_app, name="fsm")  # noqa: E402,E702
from mbs_jitter.cli_structure import app as structure_app; app.add_typer(structure_app, name="structure")  # noqa: E402,E702
from mbs_jitter.cli_budget import app as budget_app; app.add_typer(budget_app, name="budget")  # noqa: E402,E702
from mbs_jitter.cli_budget import calibrate_app; app.add_typer(calibrate_app, name="calibrate")  # noqa: E402,E702
from mbs_jitter.cli_hifi import app as hifi_app; app.add_typer(hifi_app, name="hifi")  # noqa: E402,E702
from mbs_jitter.cli_view import app as view_app; app.add_typer(view_app, name="view")  # noqa: E402,E702
from mbs_jitter.cli_lft import lft_command; app.command("lft")(lft_command)  # noqa: E402,E702
from mbs_jitter.cli_campaign import app as campaign_app; app.add_typer(campaign_app, name="campaign")  # noqa: E402,E702
