"""The paper's findings as the calibration's objective: what the reference case should reproduce, and the score.

The findings (:data:`FINDINGS`, Sanfedino et al. 2017, section 3 and Fig. 13, on the cases
:data:`PAPER_CASES`): RPE missed at full step and at 1/2 micro-step, met from 1/4 on
(N_red = 180), APE met by every mode, y the worst axis of the RPE, 37.42 nrad on y within 10 %
at N_red = 160, mu = 64. :func:`evaluate_findings` reads each on a case's figures
(:class:`CaseFigures`), with a residual (the log ratios to the thresholds) and a margin;
:func:`objective` scores them: the most findings met, then the smallest residual, then the
largest margin.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

__all__ = ["PAPER_CASES", "Finding", "FINDINGS", "CaseFigures", "FindingResult", "evaluate_findings", "Objective",
           "objective"]

#: the paper's RPE on y at N_red = 160, mu = 64 (section 3), rad
_PAPER_RPE_Y_N160_MU64_RAD = 37.42e-9
#: every case of the paper's findings (mu, N_red)
PAPER_CASES: tuple[tuple[int, float], ...] = tuple((m, 180.0) for m in (1, 2, 4, 8, 16, 32, 64)) + ((64, 160.0),)


@dataclass(frozen=True)
class Finding:
    """One finding of the paper the reference case should reproduce.

    Attributes
    ----------
    name : key; text : the finding in words; cases : the (mu, N_red) it is read on.
    kind : ``"rpe_fails"``, ``"rpe_met"``, ``"ape_met"``, ``"y_worst"`` or ``"rpe_y_value"``.
    """

    name: str
    text: str
    cases: tuple[tuple[int, float], ...]
    kind: str

    def to_dict(self) -> dict[str, Any]:
        """The finding as JSON data."""
        return {"name": self.name, "text": self.text, "cases": [list(c) for c in self.cases], "kind": self.kind}


_N180 = tuple(c for c in PAPER_CASES if c[1] == 180.0)
#: the paper's findings (section 3, Fig. 13), on the default convention of the budget
FINDINGS: tuple[Finding, ...] = (
    Finding("rpe_not_met_full_step", "RPE not met at full step (mu = 1, N_red = 180)", ((1, 180.0),), "rpe_fails"),
    Finding("rpe_not_met_half_step", "RPE not met at 1/2 micro-step (mu = 2, N_red = 180)", ((2, 180.0),),
            "rpe_fails"),
    Finding("rpe_met_from_quarter", "RPE met from 1/4 micro-step on (mu = 4 ... 64, N_red = 180)",
            tuple(c for c in _N180 if c[0] >= 4), "rpe_met"),
    Finding("ape_met_every_mode", "APE met by every stepping mode (N_red = 180)", _N180, "ape_met"),
    Finding("y_worst_axis", "y (the drive axis) the worst axis of the RPE (N_red = 180)", _N180, "y_worst"),
    Finding("rpe_y_n160_mu64", "N_red = 160, mu = 64: RPE on y 37.42 nrad within 10 % (not met)",
            ((64, 160.0),), "rpe_y_value"),
)


@dataclass(frozen=True)
class CaseFigures:
    """One case's figures for the objective: RPE and APE maxima per axis [rad] (APE None: not computed)."""

    mu: int
    n_red: float
    rpe_rad: Mapping[str, float]
    ape_rad: Mapping[str, float] | None
    source: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "rpe_rad", MappingProxyType({a: float(self.rpe_rad[a]) for a in "xyz"}))
        if self.ape_rad is not None:
            object.__setattr__(self, "ape_rad", MappingProxyType({a: float(self.ape_rad[a]) for a in "xyz"}))

    def to_dict(self) -> dict[str, Any]:
        """The case as JSON data."""
        return {"mu": self.mu, "n_red": self.n_red, "rpe_rad": dict(self.rpe_rad),
                "ape_rad": None if self.ape_rad is None else dict(self.ape_rad), "source": self.source}


@dataclass(frozen=True)
class FindingResult:
    """A finding evaluated on some cases.

    Attributes
    ----------
    name : the finding's key; evaluated : its cases (all or some) were there.
    met : the finding holds on the cases there (with the margin asked).
    residual : 0 when met; else by how much it is missed, sum over its cases of the log ratio
        to the threshold (for the 37.42 nrad finding: beyond the 10 % band).
    margin : for a met pass/fail finding, the smallest log ratio to the requirement; else None.
    cases : the cases used; detail : the figures in words.
    """

    name: str
    evaluated: bool
    met: bool
    residual: float
    margin: float | None
    cases: tuple[tuple[int, float], ...]
    detail: str

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON data."""
        return {"name": self.name, "evaluated": self.evaluated, "met": self.met, "residual": self.residual,
                "margin": self.margin, "cases": [list(c) for c in self.cases], "detail": self.detail}


def evaluate_findings(figures: Mapping[tuple[int, float], CaseFigures], *, rpe_req_rad: float, ape_req_rad: float,
                      los_axes: tuple[str, ...] = ("x", "y"), margin: float = 1.0,
                      findings: tuple[Finding, ...] = FINDINGS) -> tuple[FindingResult, ...]:
    """Each finding on the cases of ``figures`` there (a finding without any of its cases: not evaluated).

    Parameters
    ----------
    figures : (mu, N_red) -> the case's figures.
    rpe_req_rad, ape_req_rad : the requirements, rad.
    los_axes : the line-of-sight axes the requirements apply to.
    margin : a pass needs ``value <= req / margin``, a fail ``value >= req * margin`` (1: the bare requirement).
    findings : the findings (default :data:`FINDINGS`).

    Returns
    -------
    tuple of FindingResult, in the order of ``findings``.
    """
    if not margin >= 1.0:
        raise ValueError(f"margin = {margin!r} must be >= 1")
    lm = math.log(margin)
    out = []
    for fd in findings:
        cases = tuple(c for c in fd.cases if c in figures)
        if fd.kind == "ape_met":
            cases = tuple(c for c in cases if figures[c].ape_rad is not None)
        if not cases:
            out.append(FindingResult(fd.name, False, False, 0.0, None, (), "no case of this finding was computed"))
            continue
        res, logs, words = 0.0, [], []
        for c in cases:
            f = figures[c]
            rpe = max(f.rpe_rad[a] for a in los_axes)
            if fd.kind == "rpe_fails":
                r = math.log(rpe / rpe_req_rad)
                res += max(0.0, lm - r)
                logs.append(r)
                words.append(f"mu={c[0]}: RPE {1e9 * rpe:.3g} nrad")
            elif fd.kind == "rpe_met":
                r = math.log(rpe_req_rad / rpe)
                res += max(0.0, lm - r)
                logs.append(r)
                words.append(f"mu={c[0]}: RPE {1e9 * rpe:.3g} nrad")
            elif fd.kind == "ape_met":
                ape = max(f.ape_rad[a] for a in los_axes)
                r = math.log(ape_req_rad / ape)
                res += max(0.0, -r)
                logs.append(r)
                words.append(f"mu={c[0]}: APE {1e6 * ape:.3g} urad")
            elif fd.kind == "y_worst":
                other = max(f.rpe_rad["x"], f.rpe_rad["z"])
                r = math.log(f.rpe_rad["y"] / other) if other > 0.0 else math.inf
                res += max(0.0, -r)
                logs.append(r)
                words.append(f"mu={c[0]}: y/max(x, z) {math.exp(min(r, 50.0)):.3g}")
            elif fd.kind == "rpe_y_value":
                r = abs(math.log(f.rpe_rad["y"] / _PAPER_RPE_Y_N160_MU64_RAD))
                res += max(0.0, r - math.log(1.1))
                logs.append(math.log(1.1) - r)
                words.append(f"RPE y {1e9 * f.rpe_rad['y']:.4g} nrad (paper 37.42)")
            else:
                raise ValueError(f"finding {fd.name!r}: unknown kind {fd.kind!r}")
        met = res == 0.0 and all(x >= (lm if fd.kind in ("rpe_fails", "rpe_met") else 0.0) for x in logs)
        mg = min(logs) if met and fd.kind in ("rpe_fails", "rpe_met") else None
        out.append(FindingResult(fd.name, True, met, float(res), mg, cases, "; ".join(words)))
    return tuple(out)


@dataclass(frozen=True)
class Objective:
    """A trial's score: findings met (of those evaluated), total residual, smallest margin of the met ones."""

    met: int
    evaluated: int
    residual: float
    margin: float

    def key(self) -> tuple[float, float, float]:
        """Sort key, larger is better: most findings met, then smallest residual, then largest margin."""
        return (float(self.met), -self.residual, self.margin)

    def to_dict(self) -> dict[str, Any]:
        """The objective as JSON data."""
        return {"met": self.met, "evaluated": self.evaluated, "residual": self.residual, "margin": self.margin}


def objective(results: tuple[FindingResult, ...]) -> Objective:
    """The score of the evaluated findings.

    Parameters
    ----------
    results : the findings evaluated (:func:`evaluate_findings`).

    Returns
    -------
    Objective
    """
    ev = [r for r in results if r.evaluated]
    margins = [r.margin for r in ev if r.margin is not None]
    return Objective(sum(r.met for r in ev), len(ev), float(sum(r.residual for r in ev)),
                     float(min(margins)) if margins else 0.0)
