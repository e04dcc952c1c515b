"""The switched re-run: a campaign's worst and borderline samples run again on the switched drive.

A campaign's samples run the table's drive ``fidelity``, by default the fast level
(:data:`mbs_jitter.config.campaign.DEFAULT_SAMPLE_FIDELITY`), whose APE and RPE are verified
against the switched model to :data:`~mbs_jitter.config.campaign.FAST_FIDELITY_ERROR`. Where that
error matters, the campaign runs the sample again with the switched model
(:data:`~mbs_jitter.config.campaign.SWITCHED_FIDELITY`): the ``switched_worst`` worst samples
(largest worst-axis RPE, the campaign's worst case) and the borderline ones, whose worst-axis
APE or RPE lies within ``switched_band`` of its requirement (``|figure / requirement - 1| <=
band``: there the fast level's error could flip the verdict), at most ``switched_max`` in all
(the worst first, then the borderline samples nearest their requirement; the others are listed).

:func:`rerun_choice` picks them (a pure function of the stored records), :func:`merge_records`
puts each re-run sample's switched figures in place of its fast ones (the campaign's statistics
use the switched figure where one exists), :func:`switched_rerun` compares the two per sample
and lists the samples whose verdict changes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from mbs_jitter.campaign.summary import ResultPart
from mbs_jitter.results import AXES, PerAxis, Requirements

__all__ = ["RERUN_FOLDER", "RerunChoice", "SwitchedSample", "SwitchedRerun", "Spread", "rerun_choice",
           "merge_records", "switched_rerun", "switched_config"]

#: sub-folder of a campaign's store holding its switched re-runs (a store of its own, resumed)
RERUN_FOLDER = "switched"


def _worst(record: Mapping, metric: str) -> float:
    return max(float(record[metric][a]) for a in AXES)


def switched_config(cfg):
    """The table of the re-runs: ``cfg`` on the switched drive, in the time domain.

    Parameters
    ----------
    cfg : CampaignConfig
        the campaign table.

    Returns
    -------
    CampaignConfig
        ``cfg`` with ``fidelity`` the switched model and ``metric`` ``time``.
    """
    from mbs_jitter.config.campaign import SWITCHED_FIDELITY

    return cfg.with_updates(fidelity=SWITCHED_FIDELITY, metric="time")


@dataclass(frozen=True)
class RerunChoice(ResultPart):
    """The samples the switched model runs again, and why.

    Attributes
    ----------
    indices : tuple[int, ...]
        the samples run again, ascending.
    worst : tuple[int, ...]
        the worst samples (largest worst-axis RPE over its requirement), worst first.
    borderline : tuple[int, ...]
        every sample in the band (worst-axis APE or RPE within the band of its requirement), ascending.
    borderline_not_rerun : tuple[int, ...]
        borderline samples beyond the cap, not run again (their figures stay the fast level's), ascending.
    """

    indices: tuple[int, ...]
    worst: tuple[int, ...]
    borderline: tuple[int, ...]
    borderline_not_rerun: tuple[int, ...]


def _margins(record: Mapping, requirements: Requirements) -> tuple[float, float]:
    return (_worst(record, "ape_rad") / requirements.ape_rad - 1.0,
            _worst(record, "rpe_rad") / requirements.rpe_rad - 1.0)


def rerun_choice(records: Sequence[Mapping], requirements: Requirements, *, worst: int, band: float,
                 cap: int) -> RerunChoice:
    """The worst ``worst`` samples and the borderline ones, at most ``cap`` in all.

    Worst: largest worst-axis RPE (ties by index). Borderline: ``|APE / APE_req - 1| <= band`` or
    ``|RPE / RPE_req - 1| <= band`` on the worst axis. The worst come first; the borderline samples
    fill the rest of the cap, nearest their requirement first (the smaller of the two margins,
    ties by index). Only ``ok`` records are candidates.

    Parameters
    ----------
    records : sequence of mapping
        the campaign's stored records.
    requirements : Requirements
        the APE and RPE requirements [rad].
    worst : int
        the worst samples to run again.
    band : float
        the borderline band, relative to the requirement [-].
    cap : int
        the most samples to run again.

    Returns
    -------
    RerunChoice
        the samples chosen and why.
    """
    ok = sorted((r for r in records if r.get("status") == "ok"), key=lambda r: int(r["index"]))
    idx = [int(r["index"]) for r in ok]
    rpe = np.array([_worst(r, "rpe_rad") for r in ok], float)
    order = [idx[i] for i in np.argsort(-rpe, kind="stable")] if ok else []
    worst_ids = tuple(order[:max(0, worst)])
    near = {}
    for r in ok:
        m = min(abs(x) for x in _margins(r, requirements))
        if m <= band:
            near[int(r["index"])] = m
    chosen = list(worst_ids[:max(0, cap)])
    candidates = sorted((i for i in near if i not in chosen), key=lambda i: (near[i], i))
    room = max(0, cap - len(chosen))
    chosen += candidates[:room]
    return RerunChoice(tuple(sorted(chosen)), worst_ids, tuple(sorted(near)), tuple(sorted(candidates[room:])))


def merge_records(records: Sequence[Mapping], switched_records: Sequence[Mapping]) -> list[dict]:
    """The campaign's records with each re-run sample's switched figures in place of its fast ones.

    A sample whose re-run is stored ``ok`` takes its ``ape_rad``, ``rpe_rad``, ``time``, ``fsm``
    and ``fidelity``; its fast figures stay under ``fast_fidelity`` (``fidelity``, ``ape_rad``,
    ``rpe_rad``). A failed re-run leaves the sample's record as it is.

    Parameters
    ----------
    records : sequence of mapping
        the campaign's stored records.
    switched_records : sequence of mapping
        the re-runs' stored records (same sample indices).

    Returns
    -------
    list of dict
        the records, in the order of ``records``.
    """
    sw = {int(r["index"]): r for r in switched_records if r.get("status") == "ok"}
    out = []
    for r in records:
        s = sw.get(int(r["index"]))
        if s is None or r.get("status") != "ok":
            out.append(dict(r))
            continue
        m = dict(r)
        m["fast_fidelity"] = {"fidelity": r.get("fidelity"), "ape_rad": r["ape_rad"], "rpe_rad": r["rpe_rad"]}
        m.pop("fsm", None)
        for k in ("ape_rad", "rpe_rad", "time", "fsm", "fidelity"):
            if k in s:
                m[k] = s[k]
        out.append(m)
    return out


@dataclass(frozen=True)
class SwitchedSample(ResultPart):
    """One sample on both drives: the fast figures, the switched ones and their difference (rad per axis).

    Attributes
    ----------
    index : int
        the sample.
    reasons : tuple[str, ...]
        ``worst`` and/or ``borderline``.
    fast_ape_rad, fast_rpe_rad : PerAxis
        the samples' fidelity's APE and RPE maxima [rad].
    switched_ape_rad, switched_rpe_rad : PerAxis
        the switched model's [rad].
    ape_difference_rad, rpe_difference_rad : PerAxis
        switched minus fast, per axis [rad].
    ape_relative_difference, rpe_relative_difference : float or None
        worst-axis switched over worst-axis fast, minus 1 [-] (None when the fast figure is 0).
    fast_ape_ok, fast_rpe_ok, switched_ape_ok, switched_rpe_ok : bool
        each figure meets its requirement on every axis.
    verdict_changed : bool
        the two drives give another verdict (APE or RPE met or not).
    """

    index: int
    reasons: tuple[str, ...]
    fast_ape_rad: PerAxis
    fast_rpe_rad: PerAxis
    switched_ape_rad: PerAxis
    switched_rpe_rad: PerAxis
    ape_difference_rad: PerAxis
    rpe_difference_rad: PerAxis
    ape_relative_difference: float | None
    rpe_relative_difference: float | None
    fast_ape_ok: bool
    fast_rpe_ok: bool
    switched_ape_ok: bool
    switched_rpe_ok: bool
    verdict_changed: bool


@dataclass(frozen=True)
class Spread(ResultPart):
    """Smallest, median and largest of a difference over the re-run samples [-].

    Attributes
    ----------
    min, median, max : float
        the smallest, median and largest value.
    """

    min: float
    median: float
    max: float


@dataclass(frozen=True)
class SwitchedRerun(ResultPart):
    """The campaign's worst and borderline samples on the switched drive, against their fast figures.

    Attributes
    ----------
    fidelity : str
        the samples' drive fidelity.
    reference : str
        the drive they are run again with (the switched model).
    band : float
        the borderline band, relative to the requirement [-].
    n_worst, cap : int
        the worst samples asked for, and the most samples run again.
    choice : RerunChoice
        the samples chosen and why.
    n_rerun : int
        samples run again and stored ``ok``.
    n_failed : int
        re-runs stored as failed (their statistics keep the fast figure).
    complete : bool
        every chosen sample's re-run is stored (False: interrupted; run again to resume).
    rpe_relative_difference, ape_relative_difference : Spread or None
        worst-axis switched / fast - 1 over the re-run samples (None when none).
    verdict_changed : tuple[int, ...]
        the samples whose verdict (APE or RPE met) differs between the two drives.
    duration_s, settle_s : float
        the time-domain runs' [s].
    samples : tuple[SwitchedSample, ...]
        every re-run sample, by index.
    """

    fidelity: str
    reference: str
    band: float
    n_worst: int
    cap: int
    choice: RerunChoice
    n_rerun: int
    n_failed: int
    complete: bool
    rpe_relative_difference: Spread | None
    ape_relative_difference: Spread | None
    verdict_changed: tuple[int, ...]
    duration_s: float
    settle_s: float
    samples: tuple[SwitchedSample, ...]


def _spread(values: list[float]) -> Spread | None:
    if not values:
        return None
    v = np.asarray(values, float)
    return Spread(float(v.min()), float(np.median(v)), float(v.max()))


def switched_rerun(cfg, records: Sequence[Mapping], switched_records: Sequence[Mapping], choice: RerunChoice,
                   requirements: Requirements, *, duration_s: float, settle_s: float,
                   complete: bool) -> SwitchedRerun:
    """Compare the chosen samples' fast records with their switched re-runs.

    Parameters
    ----------
    cfg : CampaignConfig
        the campaign table (its fidelity, band, worst count and cap).
    records : sequence of mapping
        the campaign's stored records.
    switched_records : sequence of mapping
        the re-runs' stored records.
    choice : RerunChoice
        the samples chosen (:func:`rerun_choice`).
    requirements : Requirements
        the APE and RPE requirements [rad].
    duration_s, settle_s : float
        the time-domain runs' duration and settling time [s].
    complete : bool
        every chosen re-run is stored.

    Returns
    -------
    SwitchedRerun
        per sample the two drives' figures and their difference; the verdicts that change.
    """
    from mbs_jitter.config.campaign import SWITCHED_FIDELITY

    fast = {int(r["index"]): r for r in records if r.get("status") == "ok"}
    sw = {int(r["index"]): r for r in switched_records}
    worst, border = set(choice.worst), set(choice.borderline)
    samples, n_failed = [], 0
    for i in choice.indices:
        s = sw.get(i)
        if s is None or i not in fast:
            continue
        if s.get("status") != "ok":
            n_failed += 1
            continue
        f = fast[i]
        ok = {(who, m): _worst(rec, f"{m}_rad") <= getattr(requirements, f"{m}_rad")
              for who, rec in (("fast", f), ("switched", s)) for m in ("ape", "rpe")}
        diff = {m: PerAxis.of({a: float(s[m][a]) - float(f[m][a]) for a in AXES}) for m in ("ape_rad", "rpe_rad")}
        rel = {m: (_worst(s, m) / _worst(f, m) - 1.0) if _worst(f, m) > 0 else None
               for m in ("ape_rad", "rpe_rad")}
        reasons = tuple(w for w, inside in (("worst", i in worst), ("borderline", i in border)) if inside)
        changed = (ok["fast", "ape"], ok["fast", "rpe"]) != (ok["switched", "ape"], ok["switched", "rpe"])
        samples.append(SwitchedSample(
            i, reasons, PerAxis.of(f["ape_rad"]), PerAxis.of(f["rpe_rad"]), PerAxis.of(s["ape_rad"]),
            PerAxis.of(s["rpe_rad"]), diff["ape_rad"], diff["rpe_rad"], rel["ape_rad"], rel["rpe_rad"],
            ok["fast", "ape"], ok["fast", "rpe"], ok["switched", "ape"], ok["switched", "rpe"], changed))
    return SwitchedRerun(
        str(cfg.fidelity), SWITCHED_FIDELITY, float(cfg.switched_band), int(cfg.switched_worst),
        int(cfg.switched_max), choice, len(samples), n_failed, bool(complete),
        _spread([s.rpe_relative_difference for s in samples if s.rpe_relative_difference is not None]),
        _spread([s.ape_relative_difference for s in samples if s.ape_relative_difference is not None]),
        tuple(s.index for s in samples if s.verdict_changed), float(duration_s), float(settle_s), tuple(samples))
