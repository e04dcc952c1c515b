"""``mbs-jitter campaign [SCENARIO]``: Monte Carlo / Latin hypercube / grid campaign of the budget on Dask."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mbs_jitter.cli._common import fail, load_scenario_or_fail, print_json, run_job
from mbs_jitter.config.limits import FIDELITIES, MAX_CHECK_SAMPLES, MAX_SAMPLES

__all__ = ["command"]

_MAX_PROBLEM_LINES = 20


def _table(d: dict, out: Path) -> str:
    lines = [f"campaign: {d['n_done']}/{d['n_samples']} samples ({d['n_failed']} failed), "
             f"{d['computed_now']} computed now, {d['wall_s']:.1f} s, results in {out}",
             f"  table: {d['campaign_table']}"]
    p = d.get("prob_rpe_ok") or {}
    if p:
        lines.append(f"  P(RPE met) = {p['estimate']:.3f}, {d['confidence']:.0%} interval "
                     f"[{p['interval'][0]:.3f}, {p['interval'][1]:.3f}]")
    if d["metric"] == "fast" and not p:
        lines.append("  P(RPE met): withheld (the fast screen's time-domain check did not complete)")
    c = d.get("time_check")
    if c and c.get("rpe_ratio"):
        r = c["rpe_ratio"]
        lines.append(f"  fast / time-domain RPE on {c['n_checked']} worst and borderline samples: "
                     f"{r['min']:.2f} .. {r['max']:.2f} (median {r['median']:.2f}); verdicts agree on "
                     f"{c['verdicts_agree']}/{c['n_checked']}, fast optimistic on {len(c['fast_optimistic'])}")
    sw = d.get("switched_rerun")
    if sw:
        lines += _switched_lines(sw, d)
    if p:
        lines.append(f"  samples for a {p['target_width']:g}-wide interval at this estimate: {p['samples_needed']}")
    m = d.get("mirror")
    if m:
        q = m["prob_rpe_ok"]
        gain = "n/a" if m["rpe_gain"] is None else f"{m['rpe_gain']:.3g}"
        lines.append(f"  with the mirror: P(RPE met) = {q['estimate']:.3f}, {d['confidence']:.0%} interval "
                     f"[{q['interval'][0]:.3f}, {q['interval'][1]:.3f}] on {m['n']} samples; RPE y median "
                     f"{m['rpe_rad']['y']['p50'] * 1e9:.3g} nrad, median RPE reduction {gain}x")
    for s in d.get("sensitivity", [])[:5]:
        rho, ci = s["spearman_rho"], s.get("interval")
        band = f" [{ci[0]:+.2f}, {ci[1]:+.2f}]" if ci else ""
        lines.append(f"  sensitivity {s['parameter']}: rho = {'n/a' if rho is None else f'{rho:+.2f}'}{band}")
    switched = {x["index"] for x in sw["samples"]} if sw else set()
    for w in d.get("worst", [])[:3]:
        drive = f" ({sw['reference']} drive)" if w["index"] in switched else ""
        lines.append(f"  worst #{w['index']}{drive}: RPE y {w['rpe_rad']['y'] * 1e9:.3g} nrad at {w['parameters']} "
                     f"(re-run: --rerun {w['index']})")
    for v in d.get("worst_time_domain", []):
        lines.append(f"  time domain #{v['index']} ({v['duration_s']:g} s): RPE y "
                     f"{v['time_rpe_max_rad']['y'] * 1e9:.3g} nrad "
                     f"(campaign's metric {v['rpe_rad']['y'] * 1e9:.3g} nrad)")
    lft = d.get("lft_worst_time_domain")
    if lft:
        t = lft["time_domain"]
        lines.append(f"  LFT worst case ({lft['case']['duration_s']:g} s): RPE y "
                     f"{t['lft_worst_case']['rpe_max_rad']['y'] * 1e9:.3g} nrad, nominal "
                     f"{t['nominal']['rpe_max_rad']['y'] * 1e9:.3g} nrad")
    for f in d.get("failed", [])[:3]:
        lines.append(f"  failed #{f['index']}: {f['error']}")
    return "\n".join(lines)


def _switched_lines(sw: dict, d: dict) -> list[str]:
    ch = sw["choice"]
    lines = [f"  drive: samples on the {sw['fidelity']} drive; {sw['n_rerun']} of {len(ch['indices'])} worst and "
             f"borderline samples re-run on the {sw['reference']} drive ({len(ch['worst'])} worst, "
             f"{len(ch['borderline'])} within {sw['band']:g} of a requirement"
             + (f", {len(ch['borderline_not_rerun'])} of them beyond the cap of {sw['cap']}"
                if ch["borderline_not_rerun"] else "")
             + (f", {sw['n_failed']} failed" if sw["n_failed"] else "")
             + ("" if sw["complete"] else ", interrupted") + "); the statistics use the "
             + f"{sw['reference']} figure where one exists"]
    r = sw.get("rpe_relative_difference")
    if r:
        lines.append(f"  {sw['reference']} / {sw['fidelity']} - 1 on the worst-axis RPE: {r['min']:+.2%} .. "
                     f"{r['max']:+.2%} (median {r['median']:+.2%})")
    for s in sw["samples"]:
        if s["verdict_changed"]:
            verdict = {True: "met", False: "not met"}
            lines.append(f"  verdict changed #{s['index']}: RPE y {s['fast_rpe_rad']['y'] * 1e9:.4g} -> "
                         f"{s['switched_rpe_rad']['y'] * 1e9:.4g} nrad, RPE {verdict[s['fast_rpe_ok']]} -> "
                         f"{verdict[s['switched_rpe_ok']]}, APE {verdict[s['fast_ape_ok']]} -> "
                         f"{verdict[s['switched_ape_ok']]}")
    return lines


def _rerun_table(d: dict) -> str:
    lines = [f"sample {d['index']} ({d['metric']} metric, {d['wall_s']:.1f} s):"]
    lines += [f"  {k} = {v:.6g}" for k, v in sorted(d["parameters"].items())]
    for m in ("ape_rad", "rpe_rad"):
        lines.append(f"  {m.split('_')[0].upper()} [nrad]: " + ", ".join(f"{a} {d[m][a] * 1e9:.4g}" for a in "xyz"))
    f = d["record"].get("fsm")
    if f:
        lines.append(f"  with the mirror ({f['delay_ms']:.4g} ms delay, {f['frame_rate_hz']:g} frames/s): RPE [nrad] "
                     + ", ".join(f"{a} {v * 1e9:.4g}" for a, v in f["rpe_max_rad"].items()))
    if d.get("stored_problem"):
        lines.append(f"  stored sample not compared: {d['stored_problem']}")
    if d["same_as_stored"] is not None:
        lines.append(f"  same as the stored sample: {'yes' if d['same_as_stored'] else 'no'}")
    return "\n".join(lines)


def command(
    scenario: Optional[Path] = typer.Argument(None, help="Scenario TOML (default: the reference case)."),
    campaign_file: Optional[Path] = typer.Option(
        None, "--campaign", help="TOML file with a [campaign] table (default: the scenario's, else the built-in one)."),
    samples: Optional[int] = typer.Option(None, "--samples", help=f"Number of samples (1 .. {MAX_SAMPLES})."),
    plan: Optional[str] = typer.Option(None, "--plan", help="Sample plan: random, lhs or grid."),
    seed: Optional[int] = typer.Option(None, "--seed", help="Seed of the plan (>= 0)."),
    metric: Optional[str] = typer.Option(
        None, "--metric", help="Budget of each sample: time (the time-domain budget over the scenario's duration, "
                               "the default), fast (the frequency-domain screen, checked in the time domain on its "
                               "worst and borderline samples) or both."),
    check_samples: Optional[int] = typer.Option(
        None, "--check-samples", help=f"With --metric fast: samples run again in the time domain (1 .. {MAX_CHECK_SAMPLES})."),
    fidelity: Optional[str] = typer.Option(
        None, "--fidelity", help="Drive fidelity of the samples' SADM: " + ", ".join(FIDELITIES) + " (default: the "
                                 "table's, the fast level; the worst and borderline samples are re-run switched)."),
    switched_worst: Optional[int] = typer.Option(
        None, "--switched-worst", help=f"Worst samples re-run on the switched drive (0 .. {MAX_CHECK_SAMPLES})."),
    switched_band: Optional[float] = typer.Option(
        None, "--switched-band", help="Borderline band, relative to the requirement: samples within it are re-run "
                                      "on the switched drive (0 .. 0.999; default: the table's)."),
    switched_max: Optional[int] = typer.Option(
        None, "--switched-max", help=f"Most samples re-run on the switched drive (0 .. {MAX_CHECK_SAMPLES})."),
    out: Path = typer.Option(Path("campaign-output"), "--out",
                             help="Results folder (resumed if it holds this campaign)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", "--address",
                                            help="Address of an existing Dask scheduler, e.g. tcp://HOST:8786."),
    workers: int = typer.Option(2, "--workers", help="Workers of the local cluster (1 .. 64)."),
    threads: bool = typer.Option(False, "--threads",
                                 help="Local workers as threads of this process (default: processes)."),
    plot: bool = typer.Option(True, "--plot/--no-plot", help="Write histograms.png and rpe_scatter.png in OUT."),
    verify_worst: int = typer.Option(
        0, "--verify-worst",
        help="Simulate the K worst samples in the time domain on the switched drive (table's time_duration_s; "
             "0 .. 100)."),
    verify_lft: bool = typer.Option(
        False, "--verify-lft", help="Simulate the LFT analysis' worst case (needs [uncertainty]) in the time domain."),
    interval_width: float = typer.Option(
        0.05, "--interval-width",
        help="Interval width the samples-needed figure of each probability aims at (0 .. 1)."),
    rerun: Optional[int] = typer.Option(
        None, "--rerun", help="Run sample ID of this campaign again (in this process) and print its parameters "
                              "and figures; nothing is written."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an --out folder that holds another command's "
                                   "report (this campaign's store is resumed without it)."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Run or resume a campaign; print its summary (samples done and failed, metrics, P(RPE met)
    with its interval, worst samples, sensitivity). Bad input exits with status 2, a campaign whose
    samples all failed with 1, Ctrl-C with 130 (the stored samples stay; run again to resume)."""
    from mbs_jitter.jobs.campaign import CampaignOptions, rerun_sample_job, run_campaign_job
    from mbs_jitter.parallel import ParallelError

    options = run_job(CampaignOptions, samples=samples, plan=plan, seed=seed, metric=metric,
                      check_samples=check_samples, fidelity=fidelity, switched_worst=switched_worst,
                      switched_band=switched_band, switched_max=switched_max, workers=workers,
                      scheduler=scheduler, threads=threads, out=out, verify_worst=verify_worst,
                      verify_lft=verify_lft, plot=plot, interval_width=interval_width, rerun=rerun,
                      overwrite=overwrite)
    scen = load_scenario_or_fail(scenario)
    table = None
    if campaign_file is not None:
        from mbs_jitter.campaign.tables import read_campaign_file

        table = run_job(read_campaign_file, campaign_file)
    if options.rerun is not None:
        result = run_job(rerun_sample_job, scen, table, options)
        if as_json:
            print_json(result)
        else:
            typer.echo(_rerun_table(result.to_dict()))
        return

    from rich.progress import Progress

    where = options.scheduler or f"{options.workers} local worker {'threads' if options.threads else 'processes'}"

    def started(n: int) -> None:  # at once, before the cluster starts (that takes seconds)
        typer.echo(f"campaign: {n} samples on {where}; they are stored in {out} as they finish", err=True)
        bar.update(job, total=n)
    try:
        with Progress(disable=as_json, transient=True) as bar:
            job = bar.add_task("samples", total=None)
            summary = run_job(run_campaign_job, scen, table, options,
                              on_start=started,
                              on_sample=lambda i, rec: bar.advance(job))
    except KeyboardInterrupt:
        typer.echo(f"interrupted: the samples stored so far are in {out}; run the same command again to resume",
                   err=True)
        raise typer.Exit(130) from None
    except ParallelError as exc:
        fail(str(exc), code=1)
    d = summary.to_dict()
    problems = d.get("store_problems") or []
    for line in problems[:_MAX_PROBLEM_LINES]:  # a store file not used: its sample ran again
        typer.echo(f"warning: {line}", err=True)
    if len(problems) > _MAX_PROBLEM_LINES:
        typer.echo(f"warning: {len(problems) - _MAX_PROBLEM_LINES} more store files not used (every one is in "
                   f"{out}/summary.json, store_problems)", err=True)
    if as_json:
        print_json(d)
    else:
        typer.echo(_table(d, out))
    if summary.interrupted:
        typer.echo(f"interrupted: the samples stored so far are in {out}; run the same command again to resume",
                   err=True)
        raise typer.Exit(130)
    if summary.all_failed:
        first = d["failed"][0]["error"] if d["failed"] else ""
        fail(f"every one of the {d['n_done']} samples failed (first: {first}); their errors are in {out}/samples",
             code=1)
