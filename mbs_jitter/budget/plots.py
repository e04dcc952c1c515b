"""Figures of the jitter budget. Each function takes data and returns a matplotlib Figure.

matplotlib is imported inside the functions; nothing is shown or saved here.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = ["figure13", "figure13_paper", "conventions_bar_figure", "conventions_histories_figure",
           "torque_to_los_figure", "case_histories_figure"]

_AXES = ("x", "y", "z")


def _figure(**kw):
    from matplotlib.figure import Figure

    return Figure(**kw)


def figure13(cases: Sequence, ape_req_rad: float, rpe_req_rad: float, n_red: float | None = None):
    """Paper Fig. 13: APE and RPE maxima per axis against the micro-step ratio (two plots).

    Parameters
    ----------
    cases : :class:`mbs_jitter.budget.closed_loop.CaseSummary` rows (``mu``, ``n_red``,
        ``ape_max_rad``, ``rpe_max_rad`` per axis).
    ape_req_rad, rpe_req_rad : the requirements, rad.
    n_red : keep only that reduction (None: all).

    Returns
    -------
    matplotlib.figure.Figure
    """
    sel = [c for c in cases if n_red is None or abs(c.n_red - n_red) < 1e-9]
    sel = sorted(sel, key=lambda c: c.mu)
    mu = np.array([c.mu for c in sel], float)
    fig = _figure(figsize=(10, 4), layout="constrained")
    axs = fig.subplots(1, 2)
    for ax, key, req, name in ((axs[0], "ape_max_rad", ape_req_rad, "APE"), (axs[1], "rpe_max_rad", rpe_req_rad, "RPE")):
        for a, mk in zip(_AXES, ("o", "s", "^")):
            ax.semilogy(mu, [max(getattr(c, key)[a], 1e-16) for c in sel], marker=mk, label=f"{a}_b")
        ax.axhline(req, color="r", ls="--", label=f"requirement {req:.3g} rad")
        ax.set_xscale("log", base=2)
        ax.set_xticks(mu, [("full" if m == 1 else f"1/{int(m)}") for m in mu])
        ax.set_xlabel("micro-step ratio")
        ax.set_ylabel(f"{name} max (rad)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    title = "Max APE and RPE (100 ms) after settling" + ("" if n_red is None else f", N_red = {n_red:g}")
    fig.suptitle(title)
    return fig


def torque_to_los_figure(freq_hz: np.ndarray, mag_rad_per_N_m: Mapping[str, np.ndarray],
                         harmonics_hz: Mapping[str, np.ndarray]):
    """|LOS / SADM torque| against frequency, with the SADM harmonics as vertical lines.

    Parameters
    ----------
    freq_hz : (nf,) frequencies, Hz.
    mag_rad_per_N_m : axis name -> (nf,) magnitude, rad/(N m).
    harmonics_hz : label -> SADM line frequencies, Hz.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = _figure(figsize=(10, 4.5), layout="constrained")
    ax = fig.subplots()
    for a, m in mag_rad_per_N_m.items():
        ax.loglog(freq_hz, np.maximum(m, 1e-20), label=f"att_{a}")
    colors = ("C3", "C2", "C4", "C5", "C6", "C7", "C8", "C9")
    styles = ("--", ":", "-.")
    for k, ((label, fh), c) in enumerate(zip(harmonics_hz.items(), colors)):
        fh = np.asarray(fh)
        fh = fh[(fh >= freq_hz[0]) & (fh <= freq_hz[-1])]
        for i, f in enumerate(fh):
            ax.axvline(f, color=c, lw=0.9, alpha=0.8, ls=styles[k % 3], label=label if i == 0 else None)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("line of sight / SADM torque (rad/(N m))")
    ax.set_title("SADM torque (both wings, synchronised) -> line of sight, attitude loop closed")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return fig


def case_histories_figure(ds, joints: Sequence[str]):
    """Histories of one case from its results Dataset: attitude, joint angles, SADM and wheel torques.

    Parameters
    ----------
    ds : the case's ``xarray.Dataset`` (:meth:`mbs_jitter.budget.closed_loop.CaseResult.to_dataset`).
    joints : the joints' names.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = _figure(figsize=(10, 9), layout="constrained")
    axs = fig.subplots(4, 1, sharex=True)
    t = ds["time"].values
    ti = ds["interval"].values
    for a in _AXES:
        axs[0].plot(t, 1e6 * ds[f"att_{a}"].values, lw=0.7, label=f"att_{a}")
    axs[0].set_ylabel("attitude (urad)")
    for j in joints:
        axs[1].plot(t, np.rad2deg(ds[f"theta_{j}"].values), lw=0.7, label=j)
        axs[2].plot(ti, ds[f"Cm_{j}"].values, lw=0.5, label=j)
    axs[1].set_ylabel("joint angle (deg)")
    axs[2].set_ylabel("SADM torque (N m)")
    for a in _AXES:
        axs[3].plot(ti, ds[f"T_wheel_{a}"].values, lw=0.7, label=f"wheel {a}")
    axs[3].set_ylabel("wheel torque (N m)")
    axs[3].set_xlabel("time (s)")
    for ax in axs:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    fig.suptitle(ds.attrs.get("title", "budget case"))
    return fig


def _mu_label(mu: float) -> str:
    return "full" if mu == 1 else f"1/{int(mu)}"


def figure13_paper(cases: Sequence, ape_req_rad: float, rpe_req_rad: float, convention: str | None = None):
    """Paper Fig. 13 layout: APE (top) and RPE (bottom) maxima against the micro-step ratio, one panel per
    hub axis, one curve per gearbox reduction, the requirement as a dashed line.

    Parameters
    ----------
    cases : :class:`mbs_jitter.budget.closed_loop.CaseSummary` rows (``mu``, ``n_red``, ``ape_max_rad``,
        ``rpe_max_rad`` per axis, ``convention``).
    ape_req_rad, rpe_req_rad : the requirements, rad.
    convention : the RPE's window convention named in the title (None: that of the cases).

    Returns
    -------
    matplotlib.figure.Figure
    """
    conv = convention if convention is not None else "/".join(sorted({c.convention for c in cases})) or "-"
    fig = _figure(figsize=(12, 6.5), layout="constrained")
    axs = fig.subplots(2, 3, sharex=True)
    reds = sorted({c.n_red for c in cases}, reverse=True)
    mus = sorted({c.mu for c in cases})
    for col, a in enumerate(_AXES):
        for n, mk in zip(reds, ("o", "s", "^", "D", "v", "P")):
            sel = sorted((c for c in cases if c.n_red == n), key=lambda c: c.mu)
            mu = [c.mu for c in sel]
            axs[0, col].semilogy(mu, [max(c.ape_max_rad[a], 1e-16) * 1e6 for c in sel], marker=mk,
                                 label=f"N_red = {n:g}")
            axs[1, col].semilogy(mu, [max(c.rpe_max_rad[a], 1e-16) * 1e9 for c in sel], marker=mk,
                                 label=f"N_red = {n:g}")
        axs[0, col].axhline(ape_req_rad * 1e6, color="r", ls="--", label=f"requirement {ape_req_rad * 1e6:g} urad")
        axs[1, col].axhline(rpe_req_rad * 1e9, color="r", ls="--", label=f"requirement {rpe_req_rad * 1e9:g} nrad")
        axs[0, col].set_title(f"{a}_b")
        axs[0, col].set_ylabel(f"APE max {a}_b (urad)")
        axs[1, col].set_ylabel(f"RPE max {a}_b (nrad)")
        axs[1, col].set_xlabel("stepping mode (micro-step ratio)")
        for r in (0, 1):
            axs[r, col].set_xscale("log", base=2)
            axs[r, col].set_xticks(mus, [_mu_label(m) for m in mus])
            axs[r, col].grid(True, which="both", alpha=0.3)
    axs[0, 0].legend(fontsize=8)
    axs[1, 0].legend(fontsize=8)
    fig.suptitle(f"Max APE and RPE (100 ms, '{conv}' windows) after settling, per axis and gearbox reduction")
    return fig


def conventions_bar_figure(case, rpe_req_rad: float):
    """The RPE maximum of one case under each window convention, grouped per hub axis (log scale).

    Parameters
    ----------
    case : a :class:`mbs_jitter.budget.closed_loop.CaseSummary` with ``rpe_max_rad_by_convention``.
    rpe_req_rad : the RPE requirement, rad (dashed line).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If the case has no figures per convention.
    """
    from mbs_jitter.pointing import CONVENTIONS

    by = case.rpe_max_rad_by_convention
    if by is None:
        raise ValueError(f"case {case.label} has no RPE per convention (rpe_max_rad_by_convention is None)")
    fig = _figure(figsize=(9, 4.5), layout="constrained")
    ax = fig.subplots()
    width = 0.8 / len(CONVENTIONS)
    for k, conv in enumerate(CONVENTIONS):
        xs = np.arange(len(_AXES)) + (k - (len(CONVENTIONS) - 1) / 2) * width
        vals = [max(by[conv][a], 1e-16) * 1e9 for a in _AXES]
        bars = ax.bar(xs, vals, width, label=conv + (" (decides)" if conv == case.convention else ""))
        ax.bar_label(bars, [f"{v:.3g}" for v in vals], fontsize=7, rotation=90, padding=2)
    ax.axhline(rpe_req_rad * 1e9, color="r", ls="--", label=f"requirement {rpe_req_rad * 1e9:g} nrad")
    ax.set_yscale("log")
    ax.set_xticks(np.arange(len(_AXES)), [f"{a}_b" for a in _AXES])
    ax.set_ylabel("RPE max (nrad)")
    ax.grid(True, axis="y", which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"RPE (100 ms) by window convention, {case.label}")
    return fig


def conventions_histories_figure(histories: Mapping[str, object], rpe_req_rad: float,
                                 axes: Sequence[str] = ("x", "y"), zoom_s: float = 1.0, block_s: float = 1.0):
    """RPE histories of one case under each window convention, per axis.

    Top row: the largest |RPE| in each ``block_s`` block over the whole run (the envelope: every
    peak shown, where plotting every ``k``-th sample would miss them). Bottom row: the signed
    histories over ``zoom_s`` around the instant of the largest ``"all"`` RPE on that axis.

    Parameters
    ----------
    histories : convention -> :class:`mbs_jitter.pointing.MetricHistories` of the same record.
    rpe_req_rad : the RPE requirement, rad (dashed lines).
    axes : the axes to draw (names of the histories' columns).
    zoom_s, block_s : length of the zoom and of the envelope's blocks, s.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = _figure(figsize=(12, 7), layout="constrained")
    axs = fig.subplots(2, len(axes), squeeze=False)
    ref = histories.get("all", next(iter(histories.values())))
    for col, a in enumerate(axes):
        j_ref = ref.axes.index(a)
        i_peak = int(np.argmax(np.abs(ref.rpe_rad[:, j_ref])))
        t_peak = float(ref.t_s[i_peak])
        for conv, h in histories.items():
            j = h.axes.index(a)
            r = np.abs(h.rpe_rad[:, j])
            dt = h.assumptions.dt_s
            nb = max(1, int(round(block_s / dt)))
            m = r.size // nb
            if m >= 1:
                env = r[: m * nb].reshape(m, nb).max(axis=1)
                axs[0, col].semilogy(h.t_s[: m * nb: nb] + 0.5 * block_s, np.maximum(env, 1e-18) * 1e9, lw=0.8,
                                     label=conv)
            sel = np.abs(h.t_s - t_peak) <= 0.5 * zoom_s
            axs[1, col].plot(h.t_s[sel], h.rpe_rad[sel, j] * 1e9, lw=0.8, label=conv)
        axs[0, col].axhline(rpe_req_rad * 1e9, color="r", ls="--", lw=0.8)
        for s in (1, -1):
            axs[1, col].axhline(s * rpe_req_rad * 1e9, color="r", ls="--", lw=0.8)
        axs[0, col].set_ylabel(f"max |RPE| {a}_b per {block_s:g} s (nrad)")
        axs[1, col].set_ylabel(f"RPE {a}_b (nrad)")
        axs[0, col].set_xlabel("time (s)")
        axs[1, col].set_xlabel(f"time (s), {zoom_s:g} s around the largest 'all' RPE")
        for r_ in (0, 1):
            axs[r_, col].grid(True, which="both", alpha=0.3)
    axs[0, 0].legend(fontsize=8)
    fig.suptitle("RPE (100 ms) histories by window convention ('all': worst window containing each instant)")
    return fig
