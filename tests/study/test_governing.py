"""The study on a bridge whose reference midspan does not govern: two equal spans,
the 5-axle truck. The headline, the IM-vs-speed table and the design-code text
lead with the governing value of each effect over every output point; the traffic
cases are judged at every point (a convoy governs the pier's hogging moment);
``--realisations`` caps every case and the estimate counts what runs."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scenario_helpers import rows

TWO_SPANS = """
[bridge]
spans = [25.0, 25.0]
flexural_rigidity = 3.5e10
mass_per_length = 9000.0
damping_ratio = 0.03
modes = 4
elements = 20

[vehicle]
preset = "eu-5-axle"

[road]
approach = 10.0

[run]
time_step = 0.01

[study]
speeds_kmh = [90.0]
speed_class = "b"
classes = ["B"]
class_speed_kmh = 90.0
cosim = false
"""

GROUP_OF = {("midspan", "deflection"): "deflection", ("midspan", "moment"): "sagging moment",
            ("support", "moment"): "hogging moment", ("support", "reaction"): "reaction"}


@pytest.fixture(scope="module")
def two_span_study(tmp_path_factory):
    from vbi_cosim.cli.main import main
    folder = tmp_path_factory.mktemp("two")
    (folder / "study.toml").write_text(TWO_SPANS)
    out = folder / "out"
    assert main(["study", "--config", str(folder / "study.toml"), "--realisations", "3",
                 "--out", str(out), "--workers", "1", "--quiet"]) == 0
    return str(folder / "study.toml"), str(out), (out / "report.md").read_text()


def expected_governing(out) -> dict:
    """{group: point} from the per-point table: the largest characteristic dynamic
    value |static| (1 + IM char), the static extreme fixed per case."""
    best = {}
    for r in rows(out, "im_points"):
        group = GROUP_OF[(r["point"].split("_")[0], r["effect"])]
        value = abs(float(r["static"])) * (1 + float(r["IM char [%]"]) / 100)
        if group not in best or value > best[group][1]:
            best[group] = (r["point"], value, float(r["IM char [%]"]))
    return best


def test_the_governing_values_lead_the_report(two_span_study):
    _, out, report = two_span_study
    best = expected_governing(out)
    assert set(best) == {"deflection", "sagging moment", "hogging moment", "reaction"}
    table = {r["effect"]: r for r in rows(out, "im_governing")}
    for group, (point, value, im) in best.items():
        assert table[group]["point"] == point
        assert float(table[group]["dynamic char"]) == pytest.approx(value, rel=1e-9)
        assert float(table[group]["IM char [%]"]) == pytest.approx(im, rel=1e-9)
    assert best["hogging moment"][0] == "support_1"
    head = next(line for line in report.splitlines() if line.startswith("Governing values"))
    for group, (point, _, _) in best.items():
        assert f"{group} " in head and point in head
    ims = report.index("## IM vs speed")
    assert report.index("im_governing.csv", ims) < report.index("im_midspan.csv", ims)
    codes = next(line for line in report.splitlines() if line.startswith("Our characteristic IM"))
    assert best["deflection"][0] in codes and "hogging moment" in codes


def hogging_envelope(loads, offsets, span, step=0.05) -> float:
    """The largest hogging moment over the pier of two equal spans [N m] of axle
    loads moved over the deck: the closed-form influence line M(x) = -x (L^2 - x^2)
    / (4 L^2) per unit load at x from the nearer end support (either span)."""
    front = np.arange(0.0, 2 * span + offsets.max() + step, step)
    x = front[:, None] - offsets[None, :]
    d = np.where(x <= span, x, 2 * span - x)
    on = (x >= 0) & (x <= 2 * span)
    m = np.where(on, -d * (span**2 - d**2) / (4 * span**2), 0.0)
    return float(-np.min(m @ loads))


@pytest.fixture(scope="module")
def traffic_study(tmp_path_factory):
    from vbi_cosim.cli.main import main
    folder = tmp_path_factory.mktemp("traffic")
    text = TWO_SPANS.replace("cosim = false", "cosim = false\ntraffic = true")
    (folder / "study.toml").write_text(text)
    out = folder / "out"
    assert main(["study", "--config", str(folder / "study.toml"), "--realisations", "2",
                 "--out", str(out), "--workers", "1", "--quiet"]) == 0
    return str(folder / "study.toml"), str(out), (out / "report.md").read_text()


def test_traffic_is_judged_at_the_pier_where_a_convoy_governs(traffic_study):
    from vbi_cosim.core.vehicle import static_axle_loads, vehicle_model
    from vbi_cosim.study import load_study_config
    from vbi_cosim.study.traffic import CLEAR_GAP
    cfg, out, report = traffic_study
    base, _ = load_study_config(cfg)
    truck = base.vehicle
    loads = static_axle_loads(truck)
    offsets = np.asarray(vehicle_model(truck).axle_offset)
    headway = truck.wheelbase + CLEAR_GAP
    table = {(r["traffic"], r["effect"]): r for r in rows(out, "traffic_governing")}
    single = table[("single", "hogging moment")]
    convoy = table[("convoy 2", "hogging moment")]
    assert single["point"] == convoy["point"] == "support_1"
    for row, axle_loads, axle_offsets in (
            (single, loads, offsets),
            (convoy, np.concatenate([loads, loads]),
             np.concatenate([offsets, offsets + headway]))):
        exact = hogging_envelope(axle_loads, axle_offsets, 25.0)
        # the static crossing samples the positions v dt = 0.25 m apart
        assert float(row["static"]) == pytest.approx(1e-3 * exact, rel=5e-3)
    assert float(convoy["static"]) > 1.5 * float(single["static"])
    assert float(convoy["ratio to single [-]"]) > 1.3
    assert "Governing traffic per effect" in report and "hogging moment" in report


def test_realisations_caps_every_case_and_the_estimate_counts_them(traffic_study):
    """--realisations 2 gave every case, traffic too, two realisations; the
    estimate counts the crossings that ran."""
    from vbi_cosim.study import load_study_config, traffic
    from vbi_cosim.study.estimate import estimate
    from vbi_cosim.study.scenarios import study_cases
    cfg, out, _ = traffic_study
    assert {int(r["realisations"]) for r in rows(out, "traffic_governing")} == {2}
    ran = sum(1 for _ in rows(out, "realisations"))
    base, settings = load_study_config(cfg)
    settings = replace(settings, realisations=2)
    assert settings.traffic_runs == 2
    assert replace(settings, traffic_realisations=1).traffic_runs == 1
    one = replace(settings, realisations=1, traffic_realisations=1)
    probe = study_cases(base, one, paper_variant=False) + traffic.traffic_study_cases(base, one)
    traffic_crossings = 2 * len(traffic.TRAFFIC)
    assert estimate(probe, 1, (2, 2), load=0.0).crossings == ran + traffic_crossings


def test_the_estimate_slows_with_the_load():
    from vbi_cosim.study.estimate import contention
    assert contention(2, cores=2, load=0.0) == 1.0
    assert contention(2, cores=2, load=4.0) == 3.0
    assert contention(1, cores=4, load=1.0) == 1.0


def test_the_estimate_counts_the_unilateral_re_runs_of_a_rough_road():
    from vbi_cosim.core.presets import teesta
    from vbi_cosim.study.estimate import case_seconds, lifts_off
    from vbi_cosim.study.scenarios import Case, at_speed
    s = teesta()
    seeds = tuple(range(10))
    rough = {c: Case("default", "rough", c, 80.0, at_speed(s, c, 80.0), seeds)
             for c in ("C-D", "D-E")}
    assert not lifts_off(rough["C-D"].scenario) and lifts_off(rough["D-E"].scenario)
    linear = replace(rough["D-E"], scenario=replace(
        rough["D-E"].scenario, run=replace(rough["D-E"].scenario.run, contact="linear")))
    assert not lifts_off(linear.scenario)
    assert case_seconds(rough["D-E"]) > 2 * case_seconds(linear)
