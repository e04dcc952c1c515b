"""The ``demo`` job: the main job on the built-in reference case (what ``make demo`` runs).

The linear model (``model.json``, the singular values of hub torque -> attitude at three tilts,
paper Fig. 4, as :mod:`mbs_jitter.jobs.model` computes them), then the jitter budget (:func:`mbs_jitter.jobs.budget.run_budget`: the
``[budget]`` table's micro-step sweep and the mirror case with its CCD delays) in
``OUT/budget``, and one ``OUT/summary.md`` of both, generated from the results.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from mbs_io import to_jsonable
from mbs_jitter.config.limits import MAX_CASE_DURATION_S
from mbs_jitter.jobs._base import JobResult

__all__ = ["DemoResult", "run_demo"]


@dataclass(frozen=True)
class DemoResult(JobResult):
    """What the demo computed and wrote.

    Attributes
    ----------
    out_dir : the output folder.
    model : the reference spacecraft's linear model summary (:meth:`mbs_jitter.linear.ModelSummary.to_dict`).
    budget : the jitter budget (:class:`mbs_jitter.jobs.budget.BudgetResult`), its report in ``out_dir/budget``.
    summary : the text of ``out_dir/summary.md``.
    files : the files written at the top of ``out_dir`` (the budget's are in its report folder).
    wall_s : wall time, s.
    """

    out_dir: str
    model: Mapping[str, Any]
    budget: Any
    summary: str
    files: tuple[str, ...]
    wall_s: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "model", MappingProxyType(dict(self.model)))

    @property
    def interrupted(self) -> bool:
        """The budget was stopped early (Ctrl-C)."""
        return bool(self.budget.interrupted)

    def to_dict(self) -> dict[str, Any]:
        """``{"out_dir", "model", "budget", "files", "wall_s"}``."""
        return {"out_dir": self.out_dir, "model": to_jsonable(dict(self.model)), "budget": self.budget.to_dict(),
                "files": list(self.files), "wall_s": self.wall_s}


def _model_lines(name: str, model: Mapping[str, Any]) -> list[str]:
    from mbs_jitter.jobs.model import DEFAULT_PLOT_TILTS_DEG

    return [
        f"# {name}: linear model",
        "",
        f"- total mass {model['total_mass_kg']:.2f} kg, centre of mass {np.round(model['com_m'], 4).tolist()} m",
        f"- first flexible modes, drives locked: {np.round(model['frequencies_locked_hz'][:6], 3).tolist()} Hz",
        f"- first flexible modes, drives free: {np.round(model['frequencies_free_hz'][:6], 3).tolist()} Hz",
        f"- inverse model: {model['n_states']} states, inputs {model['inputs']}",
        "- figure: singular_values.png (hub torque -> attitude at tilts "
        + ", ".join(f"{t:g}" for t in DEFAULT_PLOT_TILTS_DEG) + " deg; paper Fig. 4)",
        "",
        "Assumptions:",
        *[f"- {a}" for a in model["assumptions"]],
    ]


def run_demo(out_dir: str | Path, *, progress: Callable[[Any, int, int], None] | None = None,
             budget_duration_s: float | None = None, workers: int = 2, overwrite: bool = False) -> DemoResult:
    """Run the demo into ``out_dir``.

    Parameters
    ----------
    out_dir : output folder (checked before any work).
    progress : the budget's progress callback (see :func:`mbs_jitter.jobs.budget.run_budget`).
    budget_duration_s : simulated time per budget case, s (default: the ``[budget]`` table, 1000 s);
        a shorter run settles for a tenth of it (at most 100 s) and switches the mirror on then, as
        the summary's notes say.
    workers : worker processes of the budget sweep.
    overwrite : replace an ``out_dir`` that holds other files than an earlier demo's, whole.

    Returns
    -------
    DemoResult

    Raises
    ------
    mbs_io.OutputPathError, mbs_jitter.jobs._base.OptionError
        A folder that cannot be written, options out of range (before any work).
    """
    from mbs_io import check_output, claim_folder, save_figure, seal_folder, write_json, write_text
    from mbs_jitter import linear
    from mbs_jitter.budget.report import summary_markdown
    from mbs_jitter.jobs._base import check_number
    from mbs_jitter.jobs.budget import BudgetOptions, run_budget
    from mbs_jitter.jobs.model import DEFAULT_PLOT_TILTS_DEG, attitude_singular_values
    from mbs_jitter.plotting import plot_singular_values
    from mbs_jitter.scenario import build_spacecraft, load_scenario

    t0 = time.perf_counter()
    out = check_output(out_dir, kind="dir", option="--out")
    notes: tuple[str, ...] = ()
    settle = None
    scenario = load_scenario(None)
    if budget_duration_s is not None:
        check_number("--budget-duration-s", budget_duration_s, low=0.0, low_open=True, high=MAX_CASE_DURATION_S,
                     unit="s")
        settle = min(100.0, 0.1 * float(budget_duration_s))
        notes = (f"the demo ran {budget_duration_s:g} s per case with {settle:g} s of settling, the mirror switched "
                 f"on at {settle:g} s, instead of the paper's 1000 s, 100 s and 100 s (--budget-duration-s)",)
    options = BudgetOptions(duration_s=budget_duration_s, settle_s=settle, with_fsm=True, workers=workers,
                            out_dir=out / "budget", notes=notes)
    claim_folder(out, command="demo", overwrite=overwrite)  # the folder is this run's alone
    if settle is not None:
        _, _, table = scenario.tables()
        scenario = scenario.model_copy(update={"budget": table.with_updates(fsm_switch_on_s=settle)})
    sc = build_spacecraft(scenario)
    model = linear.summarise(sc).to_dict()
    fig = plot_singular_values(attitude_singular_values(scenario, DEFAULT_PLOT_TILTS_DEG),
                               title=f"{sc.name}: hub torque -> attitude (inverse model)")
    files = [str(save_figure(fig, out / "singular_values.png")), str(write_json(model, out / "model.json"))]
    budget = run_budget(scenario, options, on_case_done=progress)
    model_lines = _model_lines(sc.name, model)
    text = "\n".join(model_lines) + "\n\n" + summary_markdown(budget, notes=notes, level=2)
    files.append(str(write_text(out / "summary.md", text)))
    seal_folder(out, command="demo")
    return DemoResult(out_dir=str(out), model=model, budget=budget, summary=text, files=tuple(files),
                      wall_s=time.perf_counter() - t0)
