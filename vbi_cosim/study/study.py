"""The study driver: scenario set -> execution -> tables, figures, report."""
from __future__ import annotations

import os
import sys
import time
from dataclasses import replace

from .. import io
from . import analysis, bridge_points, paper, paper_comparison, plots, report, traffic
from .estimate import LONG_RUN_S, check_feasible, estimate
from .executors import default_workers, execute
from ..core.road import realisation_seeds
from .scenarios import study_cases, variant_scenario
from .settings import StudySettings, study_to_toml


def run_study(base, settings: StudySettings, out: str = "study-out", *, resume: bool = False,
              workers: int | None = None, scheduler: str | None = None,
              progress: bool = True, hypotheses: int | None = None) -> dict:
    """Run the whole study and write ``out/report.md``, ``out/tables/*.csv``,
    ``out/figures/*.png``, ``out/study.toml``; returns the paths and timings.
    ``hypotheses``: also run the hypotheses for the gap to the paper over that many
    realisations (``out/hypotheses.md``, ``out/tables/hypotheses.csv``, a section of
    the report)."""
    start = time.perf_counter()
    is_paper = check_request(base, settings, hypotheses)
    overlays = paper_comparison.figure_overlays(settings) if is_paper else {}
    with_paper = is_paper and settings.paper_variant
    announce_cost(base, settings, with_paper, workers or default_workers(), progress)
    cases = study_cases(base, settings, paper_variant=with_paper)
    cases += traffic.traffic_study_cases(base, settings)
    os.makedirs(out, exist_ok=True)
    config_text = study_to_toml(base, settings, paper_keys=is_paper)
    io.write_text(os.path.join(out, "study.toml"), config_text)
    figures = {}

    def draw(done: dict) -> None:
        """The figures need every case but the co-simulation check: drawn here while
        it still runs (same figures as after it)."""
        part = {c.key: done[c.key] for c in plotted}
        variants = {v: variant_scenario(base, v, settings)
                    for v in analysis.Results(part).variants()}
        figures.update(plots.all_figures(analysis.Results(part), settings, base,
                                         os.path.join(out, "figures"), overlays, variants))

    plotted = [c for c in cases if c.kind not in ("cosim", "traffic")]
    results = execute(cases, out, resume=resume, workers=workers, scheduler=scheduler,
                      points=settings.series_points, progress=progress,
                      when_done=[([c.key for c in plotted], draw)])
    hypotheses_text = None
    if hypotheses is not None:
        from . import hypotheses as gap
        hypotheses_text = gap.write(out, base, hypotheses, settings.seed, progress=progress)
    compute_end = time.perf_counter()
    traffic_results = [r for r in results.values() if r["kind"] == "traffic"]
    res = analysis.Results({k: r for k, r in results.items() if r["kind"] != "traffic"})
    tables = build_tables(res, base, settings)
    tables["traffic"] = traffic.traffic_table(traffic_results)
    tables["traffic_governing"] = traffic.traffic_governing_table(traffic_results)
    if is_paper:
        tables.update(paper_comparison.comparison_tables(res, settings))
    for t in tables.values():
        if t is not None:
            t.write_csv(os.path.join(out, "tables", f"{t.name}.csv"))
    timing = {"wall_s": time.perf_counter() - start, "execution_s": compute_end - start,
              "compute_s": sum(r.get("elapsed_s", 0.0) for r in results.values()),
              "cases": len(cases), "workers": workers, "scheduler": scheduler,
              "resumed": resume}
    comparison = (paper_comparison.section(res, tables, base, settings, hypotheses_text)
                  if is_paper else None)
    text = report.render(res, tables, figures, base, settings, config_text, timing,
                         comparison=comparison, title=paper.CASE if is_paper else None,
                         traffic=traffic.traffic_section(
                             tables["traffic"], base, settings, traffic_results,
                             governing=tables["traffic_governing"]))
    path = os.path.join(out, "report.md")
    io.write_text(path, text)
    return {"report": path, "tables": {k: os.path.join(out, "tables", f"{t.name}.csv")
                                       for k, t in tables.items() if t is not None},
            "figures": {k: os.path.join(out, "figures", f) for k, f in figures.items()},
            "timing": timing, "results": results}


def check_request(base, settings: StudySettings, hypotheses: int | None) -> bool:
    """Refuse what the study cannot do (ValueError naming it); True if the scenario
    is the paper's."""
    if base.road.profile is not None:
        raise ValueError(f"[road] profile = {base.road.profile!r}: the study draws random "
                         "profiles per road class and seed; run a measured profile with "
                         "vbi-cosim simulate --config")
    is_paper = paper.is_paper_scenario(base, settings)
    if hypotheses is not None and not is_paper:
        raise ValueError("--paper-hypotheses: only for the paper's scenario (the teesta "
                         "preset's bridge and vehicle, speeds among "
                         f"{', '.join(f'{v:g}' for v in paper.SPEEDS_KMH)} km/h on class "
                         f"{paper.SPEED_SERIES_CLASS}); this scenario is another")
    return is_paper


def announce_cost(base, settings: StudySettings, with_paper: bool, workers: int,
                  progress: bool) -> None:
    """Estimate the study from a one-realisation probe of its cases: refuse it if this
    machine cannot run it, print the estimate before a long run."""
    one = replace(settings, realisations=1, traffic_realisations=1)
    probe = study_cases(base, one, paper_variant=with_paper)
    probe += traffic.traffic_study_cases(base, one)
    cost = estimate(probe, workers, (settings.realisations, settings.traffic_runs))
    check_feasible(cost)
    if progress and cost.seconds > LONG_RUN_S:
        print(f"study: {cost.describe()} (estimate)", file=sys.stderr)


def build_tables(res: analysis.Results, base, settings: StudySettings) -> dict:
    """The general tables of the study (every one from the scenario that ran)."""
    tables = [analysis.im_wheels_table(res, settings), analysis.im_midspan_table(res, settings),
              analysis.force_table(res, settings), analysis.class_table(res, settings),
              analysis.lift_off_table(res),
              analysis.interaction_table(res, settings), analysis.static_table(res),
              analysis.smooth_table(res, settings), analysis.codes_table(base),
              analysis.cosim_table(res)]
    tables += [analysis.im_summary_table(res, variant) for variant in res.variants()]
    tables += [analysis.statistics_table(res), analysis.realisations_table(res),
               analysis.seeds_table(realisation_seeds(settings.seed, settings.realisations))]
    out = {t.name: t for t in tables if t is not None}
    out.update(bridge_points.tables(res, settings, base))
    return out
