"""The ``mbs-jitter`` command line: one plain command per capability.

Each command lives in a module of this package that imports only typer at module level; it
parses its options, calls one job of :mod:`mbs_jitter.jobs` (imported inside the command),
and formats the result. ``mbs-jitter --help`` therefore loads no numerical library.
Help texts are plain text (no markup), so ``[sadm]`` prints as written.
"""

from __future__ import annotations

import typer

__all__ = ["app", "main"]

app = typer.Typer(
    name="mbs-jitter",
    help="Spacecraft micro-vibration and pointing-jitter analysis.",
    no_args_is_help=True,
    add_completion=False,
    rich_markup_mode=None,
    pretty_exceptions_enable=False,
)

from mbs_jitter.cli import (budget, calibrate, campaign, demo, design, fsm, hifi, lft, model,  # noqa: E402
                            nastran, sadm, sources, structure, validate, view)

# in the order `mbs-jitter --help` lists them: the model, its parts, the drive, the budget and beyond
app.command("model")(model.command)
app.command("structure")(structure.command)
app.command("nastran")(nastran.command)
app.command("sadm")(sadm.command)
app.command("budget")(budget.command)
app.command("calibrate")(calibrate.command)
app.command("fsm")(fsm.command)
app.command("fsm-identify")(fsm.identify_command)
app.command("lft")(lft.command)
app.command("hifi")(hifi.command)
app.command("campaign")(campaign.command)
app.command("design")(design.command)
app.command("sources")(sources.command)
app.command("wheels", help=sources.WHEELS_HELP)(sources.command)
app.command("view")(view.command)
app.command("validate")(validate.command)
app.command("demo")(demo.command)


#: the signals that end a run as Ctrl-C does (a batch scheduler's or ``kill``'s SIGTERM, a closed
#: terminal's SIGHUP): finished work kept, the report written, the exit status the signal's
_STOP_SIGNALS = ("SIGTERM", "SIGHUP")


def _install_stop_signals() -> list:
    """SIGTERM and SIGHUP delivered as SIGINT would be (to the handler in force at that moment,
    so the parallel engine's deferral of SIGINT while a cluster starts applies to them too); a
    second stop signal ends the process at once with its status. SIGXFSZ (a file-size limit)
    ignored, so a write past the limit fails with an error that names the file instead of
    killing the process. Returns the list the received signals are appended to."""
    import os
    import signal

    received: list[int] = []

    def stop(signum, frame):
        if received:
            os._exit(128 + signum)          # a second signal: at once
        received.append(signum)
        handler = signal.getsignal(signal.SIGINT)
        if callable(handler):
            handler(signal.SIGINT, frame)
        elif handler != signal.SIG_IGN:
            raise KeyboardInterrupt

    for name in _STOP_SIGNALS:
        if hasattr(signal, name):
            signal.signal(getattr(signal, name), stop)
    if hasattr(signal, "SIGXFSZ"):
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    return received


def main() -> None:
    """Entry point of the ``mbs-jitter`` console script.

    Ctrl-C, SIGTERM and SIGHUP stop a run the same way (finished cases kept, the report of what
    finished written); the exit status is then 128 + the signal's number (130, 143, 129).
    """
    received = _install_stop_signals()
    try:
        app()
    except SystemExit:
        if received:
            raise SystemExit(128 + received[0]) from None
        raise
    if received:
        raise SystemExit(128 + received[0])
