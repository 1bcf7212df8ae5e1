"""A small study end to end: report, CSVs and PNGs exist, and the tables hold the
numbers of the individual runs they summarise (recomputed here with the core)."""
from __future__ import annotations

import csv
import os
from dataclasses import replace

import numpy as np
import pytest

from vbi_cosim.core.crossing import crossing
from vbi_cosim.metrics import contact_force_increase, impact_factors
from vbi_cosim.core.monolithic import simulate_moving_loads, simulate_vbi, static_crossing
from vbi_cosim.core.params import KMH

from .conftest import study_toml

SMALL = dict(speeds_kmh=[60, 100], classes=["A-B", "C-D"], realisations=3, cosim=False)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    from vbi_cosim.cli.main import main
    folder = tmp_path_factory.mktemp("study")
    cfg = folder / "study.toml"
    cfg.write_text(study_toml(**SMALL))
    out = folder / "out"
    assert main(["study", "--config", str(cfg), "--out", str(out), "--workers", "2",
                 "--quiet"]) == 0
    return str(cfg), str(out)


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_outputs_exist(study):
    _, out = study
    assert os.path.getsize(os.path.join(out, "report.md")) > 1000
    tables = os.listdir(os.path.join(out, "tables"))
    for name in ["im_under_wheels", "im_midspan", "force_by_speed", "im_by_class",
                 "with_without_vbi", "scenario_statistics", "realisations", "seeds",
                 "static_reference", "smooth_deck", "design_codes", "paper_im_by_speed"] + \
            [f"paper_table{i}" for i in range(2, 9)]:
        assert f"{name}.csv" in tables, name
    figures = os.listdir(os.path.join(out, "figures"))
    assert len([f for f in figures if f.endswith(".png")]) == 7
    for f in figures:
        with open(os.path.join(out, "figures", f), "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    report = open(os.path.join(out, "report.md")).read()
    for f in figures:
        assert f"figures/{f}" in report
    assert "Table 8" in report and "seed" in report and "numpy" in report
    assert "## Comparison with the paper" in report and "Adhikary" in report
    assert report.startswith("# Impact-factor study: Teesta Bridge")
    assert "[study]" in report                                  # the configuration
    assert "starts at rest in static equilibrium on the road at x = -approach" in report
    assert not [f for f in os.listdir(os.path.join(out, "cache")) if f.endswith(".tmp")]


def test_tables_hold_the_individual_runs(study):
    """Recompute realisation 1 of the default A-B 100 km/h case with the core and
    find its numbers in realisations.csv; the statistics summarise those rows."""
    from vbi_cosim.study import load_study_config
    cfg, out = study
    base, settings = load_study_config(cfg)
    seeds = rows(os.path.join(out, "tables", "seeds.csv"))
    seed = int(seeds[1]["seed"])
    s = replace(base, road=replace(base.road, road_class="A-B", seed=seed),
                run=replace(base.run, speed=100 * KMH))
    c = crossing(s)
    result, static = simulate_vbi(c), static_crossing(c)
    im, fi = impact_factors(result, static), contact_force_increase(result)

    runs = [r for r in rows(os.path.join(out, "tables", "realisations.csv"))
            if r["variant"] == "default" and r["scenario"] == "rough"
            and r["road class"] == "A-B" and float(r["speed [km/h]"]) == 100.0]
    assert len(runs) == settings.realisations
    mine = [r for r in runs if int(r["seed"]) == seed]
    assert len(mine) == 1 and int(mine[0]["realisation"]) == 1
    for k in ("midspan", "front", "rear"):
        assert float(mine[0][f"IM {k} [%]"]) == pytest.approx(100 * im[k], rel=1e-9)
    for w in ("front", "rear"):
        assert float(mine[0][f"force increase {w} [%]"]) == pytest.approx(100 * fi[w],
                                                                           rel=1e-9)
    stats = [r for r in rows(os.path.join(out, "tables", "scenario_statistics.csv"))
             if r["variant"] == "default" and r["scenario"] == "rough"
             and r["road class"] == "A-B" and float(r["speed [km/h]"]) == 100.0
             and r["response"] == "im_front"][0]
    values = np.array([float(r["IM front [%]"]) for r in runs])
    assert float(stats["mean"]) == pytest.approx(values.mean(), rel=1e-12)
    assert float(stats["std"]) == pytest.approx(values.std(ddof=1), rel=1e-9)
    assert float(stats["p95"]) == pytest.approx(np.percentile(values, 95), rel=1e-12)
    assert float(stats["char"]) == pytest.approx(values.mean() + 1.645 * values.std(ddof=1),
                                                 rel=1e-9)
    main = [r for r in rows(os.path.join(out, "tables", "im_under_wheels.csv"))
            if float(r["speed [km/h]"]) == 100.0][0]
    assert float(main["front mean [%]"]) == pytest.approx(values.mean(), rel=1e-12)
    paper = [r for r in rows(os.path.join(out, "tables", "paper_im_by_speed.csv"))
             if float(r["speed [km/h]"]) == 100.0][0]
    assert float(paper["ours front mean [%]"]) == pytest.approx(values.mean(), rel=1e-12)
    assert float(paper["paper front (T3) [%]"]) == 39.3


def test_moving_loads_and_paper_variant(study):
    """The no-VBI row is the core's moving-load crossing; the paper-compatible static
    reference leaves the axle masses out and keeps 2 modes."""
    from vbi_cosim.study import load_study_config
    cfg, out = study
    base, _ = load_study_config(cfg)
    s = replace(base, run=replace(base.run, speed=80 * KMH, vbi=False))
    c = crossing(s)
    im = impact_factors(simulate_moving_loads(c), static_crossing(c))
    t4 = rows(os.path.join(out, "tables", "paper_table4.csv"))
    assert float(t4[0]["ours mean [%]"]) == pytest.approx(100 * im["midspan"], rel=1e-9)
    st = rows(os.path.join(out, "tables", "static_reference.csv"))
    paper = [r for r in st if r["variant"] == "paper"][0]
    default = [r for r in st if r["variant"] == "default"][0]
    assert paper["static loads"] == "sprung-only" and int(paper["modes"]) == 2
    assert float(paper["midspan [mm]"]) < float(default["midspan [mm]"])


def test_the_report_states_the_seed_rule_and_the_governing_values(study):
    """The Seeds section gives the rule (not a list of every seed), the paper
    comparison does not say the default model cannot let a wheel fly, and the
    simple span's governing deflection is its midspan."""
    from vbi_cosim.core.road import realisation_seeds
    _, out = study
    report = open(os.path.join(out, "report.md")).read()
    seeds_section = report[report.index("## Seeds"):report.index("## Configuration")]
    seeds = realisation_seeds(2021, SMALL["realisations"])
    assert "SeedSequence([2021, i])" in seeds_section and "i = 0 .. 2" in seeds_section
    assert str(seeds[0]) in seeds_section and str(seeds[1]) not in seeds_section
    assert "does not represent (no unilateral contact)" not in report
    assert "Our default variant represents it (unilateral tyre contact" in report
    head = next(x for x in report.splitlines() if x.startswith("Governing values"))
    assert "deflection" in head and "midspan_1 (x = 25 m)" in head


def test_a_long_table_is_summarised_in_the_report():
    from vbi_cosim.study.report import LONG_TABLE_ROWS, long_table
    from vbi_cosim.study.tables import Table
    t = Table("im_summary_x", "IM", ["scenario", "response", "char [%]"])
    n = LONG_TABLE_ROWS + 10
    for i in range(n):
        t.add(f"case {i}", "IM midspan" if i % 2 else "IM front", float(i))
    block = long_table(t)
    assert f"{n} rows in all in the CSV" in block and "im_summary_x.csv" in block
    body = [x for x in block.splitlines() if x.startswith("| case")]
    assert sorted(body) == sorted([f"| case {n - 1} | IM midspan | {n - 1:.1f} |",
                                   f"| case {n - 2} | IM front | {n - 2:.1f} |"])
