"""The study's traffic case: convoy spacing and meeting timing (also where the
reference midspan is not at half the deck), its section and table in the study
(on and off, resumed), its numbers against monolithic crossings built here, and
its settings."""
from __future__ import annotations

import csv
import os
from dataclasses import replace

import numpy as np
import pytest

from vbi_cosim.config import ConfigError
from vbi_cosim.core.crossing import crossing
from vbi_cosim.metrics import impact_factors
from vbi_cosim.core.monolithic import static_crossing
from vbi_cosim.core.params import KMH, Bridge, Girder, Road, Run, Scenario, TrafficVehicle
from vbi_cosim.core.presets import h20_44, vehicle_preset
from vbi_cosim.solvers import solve
from vbi_cosim.core.road import realisation_seed
from vbi_cosim.study.traffic import CLEAR_GAP, TRAFFIC, convoy, meeting

from .conftest import load

SPEED = 60.0
TRAFFIC_RUNS = 2


def small_base(bridge=None) -> Scenario:
    b = Bridge(20.0, 6.96e10, 6818.5, elements=10, modes=4) if bridge is None else bridge
    return Scenario(b, h20_44(), Road(approach=5.0), Run(speed=16.0, time_step=2e-3))


def test_convoy_trucks_keep_the_clear_gap():
    truck = vehicle_preset("hs20-44")
    c = crossing(convoy(small_base(), truck, 3))
    wheels = c.vehicle_wheels
    for ahead, behind in zip(wheels, wheels[1:]):
        gap = c.positions[:, ahead][:, -1] - c.positions[:, behind][:, 0]
        assert np.allclose(gap, CLEAR_GAP, rtol=0, atol=1e-9)
    assert CLEAR_GAP == pytest.approx(50 * 0.3048)


def girder(spans):
    return Girder(spans=spans, flexural_rigidity=6.96e10, mass_per_length=6818.5,
                  elements=16, modes=4)


@pytest.mark.parametrize("bridge", [None, girder((12.0, 20.0)), girder((20.0, 12.0))])
def test_meeting_trucks_have_their_middles_at_the_reference_midspan_together(bridge):
    """Also where the reference midspan (middle of the longest span) is off the
    deck's middle, on either side: both trucks start off the deck."""
    base = small_base(bridge)
    x_m, span = base.bridge.reference_midspan, base.bridge.span
    truck = h20_44()
    c = crossing(meeting(base, truck))
    a, b = c.vehicle_wheels
    middle_a = c.positions[:, a].mean(axis=1)       # two axles: the wheelbase's middle
    middle_b = c.positions[:, b].mean(axis=1)
    j = int(np.argmin(np.abs(middle_a - x_m)))
    assert abs(middle_a[j] - x_m) <= 0.5 * base.run.speed * base.run.time_step
    assert middle_b[j] - x_m == pytest.approx(x_m - middle_a[j], abs=1e-9)
    assert np.all(np.diff(middle_b) < 0) and c.vehicle.wheel_names[2:] == ("v2_front", "v2_rear")
    approach = base.road.approach
    assert np.max(c.positions[0, a]) <= -approach + 1e-9
    assert np.min(c.positions[0, b]) >= span + approach - 1e-9
    # the shorter run-in of the two is exactly the approach
    assert min(-np.max(c.positions[0, a]), np.min(c.positions[0, b]) - span) \
        == pytest.approx(approach, abs=1e-9)


def table(out, name="traffic"):
    with open(os.path.join(out, "tables", f"{name}.csv"), newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def traffic_study(tmp_path_factory):
    """A tiny study with the traffic case on (one speed, two traffic realisations),
    run, then resumed from its cache."""
    from vbi_cosim.cli.main import main

    from .conftest import study_toml
    folder = tmp_path_factory.mktemp("traffic")
    cfg = folder / "study.toml"
    cfg.write_text(study_toml(speeds_kmh=[SPEED], classes=["A-B"], class_speed_kmh=SPEED,
                              realisations=2, traffic=True,
                              traffic_realisations=TRAFFIC_RUNS, cosim=False,
                              paper_variant=False))
    out = folder / "out"
    args = ["study", "--config", str(cfg), "--out", str(out), "--workers", "1", "--quiet"]
    assert main(args) == 0
    first = (out / "tables" / "traffic.csv").read_text()
    assert main(args + ["--resume"]) == 0
    return cfg, str(out), (out / "report.md").read_text(), first


def test_traffic_section_and_table_with_the_setting_on(traffic_study):
    _, out, report, first = traffic_study
    assert "## Traffic: convoys and a meeting at midspan" in report
    assert "AASHTO LRFD Art. 3.6.1.3.1" in report and "close following" in report
    assert "x_m = 25 m" in report and "start at -20 m and 70 m" in report
    rows = table(out)
    assert [r["traffic"] for r in rows] == list(TRAFFIC)
    assert all(r["realisations"] == str(TRAFFIC_RUNS) for r in rows)
    assert all(r["realisations with lift-off"] == "0" for r in rows)          # class A-B
    single = rows[0]
    assert all(r["single IM mean [%]"] == single["IM mean [%]"] for r in rows)
    # the meeting's loads mirror each other at every instant: twice one truck's static
    assert float(rows[-1]["static midspan [mm]"]) == pytest.approx(
        2 * float(single["static midspan [mm]"]), rel=1e-9)
    assert "| 60.0 | convoy 3 |" in report and "tables/traffic.csv" in report
    # resumed from the cache: the same numbers, every traffic case read back
    assert (open(os.path.join(out, "tables", "traffic.csv")).read()) == first
    assert "traffic cases (10 crossings, section *Traffic* below)" in report


def test_traffic_numbers_equal_monolithic_crossings(traffic_study):
    """The meeting (two lanes, two directions) and the single truck: midspan IM of
    each realisation by the monolithic solver with the run's tyre contact, its
    static reference the quasi-static crossing of the same two trucks, built here."""
    cfg, out, _, _ = traffic_study
    base, settings = load(str(cfg))
    x_m, approach = base.bridge.reference_midspan, base.road.approach
    truck = base.vehicle
    meet = replace(base, traffic=(TrafficVehicle(truck), TrafficVehicle(
        truck, direction=-1, lane=1, start=2 * x_m + approach)))
    ims = {"single": [], "meeting": []}
    statics = {}
    for name, scenario in (("single", base), ("meeting", meet)):
        for i in range(TRAFFIC_RUNS):
            s = replace(scenario, road=replace(scenario.road, road_class="A-B",
                                               seed=realisation_seed(settings.seed, i)),
                        run=replace(scenario.run, speed=SPEED * KMH))
            static = static_crossing(crossing(s))
            result = solve(s, method="monolithic")
            assert not result.info.get("lift_offs")
            ims[name].append(100 * impact_factors(result, static)["midspan"])
            statics[name] = 1e3 * float(np.max(-static["midspan_displacement"]))
    rows = {r["traffic"]: r for r in table(out)}
    for name in ("single", "meeting"):
        r = rows[name]
        assert float(r["IM mean [%]"]) == pytest.approx(np.mean(ims[name]), rel=1e-8)
        assert float(r["IM std [%]"]) == pytest.approx(np.std(ims[name], ddof=1), rel=1e-6)
        assert float(r["static midspan [mm]"]) == pytest.approx(statics[name], rel=1e-12)
    diff = np.subtract(ims["meeting"], ims["single"])
    assert float(rows["meeting"]["difference mean [pp]"]) == pytest.approx(np.mean(diff),
                                                                           rel=1e-7)


def test_no_traffic_section_with_the_setting_off(tmp_path):
    from vbi_cosim.cli.main import main

    from .conftest import study_toml
    cfg = tmp_path / "study.toml"
    cfg.write_text(study_toml(speeds_kmh=[SPEED], classes=["A-B"], class_speed_kmh=SPEED,
                              realisations=1, traffic=True, cosim=False, paper_variant=False))
    out = tmp_path / "out"
    assert main(["study", "--config", str(cfg), "--out", str(out), "--workers", "1",
                 "--quiet", "--no-traffic"]) == 0
    report = (out / "report.md").read_text()
    assert "## Traffic" not in report and "traffic cases" not in report
    assert not (out / "tables" / "traffic.csv").exists()
    assert "traffic = false" in (out / "study.toml").read_text()


@pytest.mark.parametrize("key, value", [("traffic_realisations", 0),
                                        ("traffic_realisations", 2.5),
                                        ("traffic", "yes"), ("traffic", 1)])
def test_bad_traffic_setting_names_the_key(write_config, key, value):
    with pytest.raises(ConfigError, match=f"\\[study\\] {key}"):
        load(write_config(**{key: value}))


def test_bad_traffic_flag_is_one_line(write_config, capsys):
    from vbi_cosim.cli.main import main
    assert main(["study", "--config", write_config(), "--traffic-realisations", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--traffic-realisations = 0" in err[0]


def test_config_prints_the_traffic_keys(capsys):
    from vbi_cosim.cli.main import main
    assert main(["config"]) == 0
    lines = capsys.readouterr().out.splitlines()
    study = lines[next(i for i, x in enumerate(lines) if x.startswith("[study]")):]
    keys = {x.split("=")[0].strip(): x for x in study if "=" in x}
    assert keys["traffic"].split("#")[0].strip() == "traffic = true"
    # not given: the traffic cases run --realisations; shown commented (TOML has no None)
    assert keys["# traffic_realisations"].startswith("# traffic_realisations = 100 ")
    assert "#" in keys["traffic"] and "per traffic case" in keys["# traffic_realisations"]


def test_lifted_traffic_runs_are_unilateral_crossings(write_config):
    """Class D-E: every wheel-lifting realisation of the meeting is the unilateral
    monolithic crossing (the batched march re-runs it), and the table counts it."""
    from vbi_cosim.study.runner import run_case
    from vbi_cosim.study.settings import StudySettings
    from vbi_cosim.study.traffic import traffic_study_cases, traffic_table
    base, _ = load(write_config())
    settings = StudySettings(speeds_kmh=(SPEED,), speed_class="D-E",
                             traffic_realisations=TRAFFIC_RUNS)
    cases = [c for c in traffic_study_cases(base, settings) if c.traffic in ("single",
                                                                             "meeting")]
    results = [run_case(c, share={}) for c in cases]
    meet = cases[1]
    for i, rec in enumerate(results[1]["records"]):
        s = meet.realisation(i)
        result = solve(s, method="monolithic")
        assert result.info["contact"] == "unilateral" and result.info["lift_offs"] >= 1
        im = impact_factors(result, static_crossing(crossing(s)))["midspan"]
        assert rec["lift_off"] and rec["im"]["midspan"] == pytest.approx(im, rel=1e-9)
    rows = {r[1]: dict(zip(traffic_table(results).columns, r))
            for r in traffic_table(results).rows}
    assert rows["meeting"]["realisations with lift-off"] == TRAFFIC_RUNS


def test_traffic_table_statistics_by_hand():
    """Mean, std (ddof 1), char = mean + 1.645 std, the paired difference and its
    standard error, from two made-up realisations; seeds must pair."""
    from vbi_cosim.study.traffic import traffic_table

    def result(name, ims, lifts, seeds=(1, 2)):
        return {"kind": "traffic", "traffic": name, "speed_kmh": SPEED,
                "static_deflection_max_m": {"midspan": 0.01},
                "records": [{"seed": s, "im": {"midspan": x}, "lift_off": lift,
                             "deflection_max_m": {"midspan": 0.01 * (1 + x)}}
                            for s, x, lift in zip(seeds, ims, lifts)]}
    t = traffic_table([result("convoy 2", [0.10, 0.04], [True, False]),
                       result("single", [0.06, 0.06], [False, False])])
    single, conv = (dict(zip(t.columns, r)) for r in t.rows)
    assert single["traffic"] == "single" and single["difference mean [pp]"] is None
    assert conv["IM mean [%]"] == pytest.approx(7.0)
    assert conv["IM std [%]"] == pytest.approx(np.sqrt(18.0))
    assert conv["IM char [%]"] == pytest.approx(7.0 + 1.645 * np.sqrt(18.0))
    assert conv["difference mean [pp]"] == pytest.approx(1.0)
    assert conv["difference sem [pp]"] == pytest.approx(np.sqrt(18.0) / np.sqrt(2.0))
    assert conv["max midspan mean [mm]"] == pytest.approx(10.7)
    assert (conv["realisations with lift-off"], conv["realisations"]) == (1, 2)
    with pytest.raises(ValueError, match="seeds differ"):
        traffic_table([result("meeting", [0.1, 0.1], [False] * 2, seeds=(1, 3)),
                       result("single", [0.06, 0.06], [False, False])])
