"""The co-design's files: ``design.json``, ``front.csv``, the trade-space figure and the recommended scenario.

Every file goes through :mod:`mbs_io` (atomic, the user's umask). ``recommended.toml`` is the
recommended candidate's scenario file, the one its time-domain verification ran on: ``mbs-jitter
budget OUT/recommended.toml`` and ``mbs-jitter campaign OUT/recommended.toml`` run that design
(its case, and its robust campaign).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["write_report", "front_csv", "REPORT_FILES"]

#: the files of a report (the recommended scenario only when there is one)
REPORT_FILES = ("design.json", "front.csv", "trade_space.png", "recommended.toml")


def front_csv(run) -> str:
    """The front as CSV text: trial, power, margins, micro-step ratio, mirror and each variable.

    Parameters
    ----------
    run : DesignRun
        the co-design.

    Returns
    -------
    str
        the CSV text (a header line, one line per point).
    """
    names = sorted({k for p in run.front for k in p.params})
    head = ["trial", "power_W", "rpe_margin", "ape_margin", "torque_margin", "rpe_rad", "mu", "mirror", *names]
    lines = [",".join(head)]
    for p in run.front:
        row = [str(p.trial), repr(p.power_W), repr(p.rpe_margin), repr(p.ape_margin), repr(p.torque_margin),
               repr(p.rpe_rad), str(p.mu), str(p.mirror), *(repr(p.params.get(n, "")) for n in names)]
        lines.append(",".join(row))
    return "\n".join(lines) + "\n"


def write_report(result, out_dir: str | Path, *, plot: bool = True) -> tuple[str, ...]:
    """Write the report of ``result`` into ``out_dir``; the names of the files written.

    Parameters
    ----------
    result : DesignResult
        the job's result (its ``run`` and ``to_dict()``).
    out_dir : str or Path
        the claimed design folder.
    plot : bool, optional
        write ``trade_space.png``.

    Returns
    -------
    tuple of str
        the files written, by name.
    """
    from mbs_io import save_figure, write_json, write_text

    out = Path(out_dir)
    run = result.run
    written = []
    write_text(out / "front.csv", front_csv(run))
    written.append("front.csv")
    if plot and run.n_ok:
        from mbs_jitter.design.plots import plot_trade_space
        from mbs_jitter.design.study import FrontPoint

        points = [FrontPoint.of(r) for r in result.records if r.get("status") == "ok"]
        fig = plot_trade_space(points, run.front, run.recommended, rpe_margin=result.rpe_margin)
        save_figure(fig, out / "trade_space.png")
        written.append("trade_space.png")
    if run.recommended is not None:
        write_text(out / "recommended.toml", Path(run.recommended.scenario).read_text(encoding="utf-8"))
        written.append("recommended.toml")
    written.append("design.json")
    write_json({**result.to_dict(), "files": written}, out / "design.json")
    return tuple(written)
