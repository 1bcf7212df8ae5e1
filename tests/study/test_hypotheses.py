"""The hypotheses for the gap to the paper: the variants are what they claim to be,
the corrected one reproduces the study's solver, and the CLI writes its outputs."""
from __future__ import annotations

import csv
import os
from dataclasses import replace

import numpy as np
import pytest

from vbi_cosim.montecarlo.seeds import simulate_seeds
from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.monolithic import static_crossing
from vbi_cosim.core.presets import h20_44, teesta
from vbi_cosim.study import hypotheses as h
from vbi_cosim.study.hypotheses.models import vehicle_matrices
from vbi_cosim.core.road import realisation_seeds
from vbi_cosim.core.vehicle import half_car_matrices

from .conftest import study_toml

HYPOTHESES = {v.name: v for v in h.HYPOTHESES}


def asymmetric(a):
    return {(i, j) for i, j in zip(*np.nonzero(~np.isclose(a, a.T, rtol=0, atol=1e-6)))}


def test_printed_stiffness_is_non_symmetric_exactly_at_the_typos():
    car = h20_44()
    _, c_ok, k_ok = half_car_matrices(car)
    m, c, k = h.printed_half_car_matrices(car)
    # eq. 1: row y_s (k_s1 for k_s2: (0,0), (0,1), (0,3)); eq. 4: row y_t2 (y_t1 for
    # y_t2: (3,2), (3,3); +theta a2: (3,1)); the other rows are the correct ones
    assert asymmetric(k) == {(0, 1), (1, 0), (0, 3), (3, 0), (1, 3), (3, 1), (2, 3), (3, 2)}
    assert np.array_equal(k[1:3], k_ok[1:3])
    assert k[0, 0] == 2 * car.front_suspension_stiffness
    assert k[3, 2] == car.rear_suspension_stiffness
    assert k[3, 3] == car.rear_tyre_stiffness
    # damping: eq. 1 is printed with c_s2 (correct), eq. 4 with +theta' a2 only
    assert asymmetric(c) == {(1, 3), (3, 1)}
    assert np.array_equal(c[:3], c_ok[:3])
    assert np.array_equal(m, np.diag(np.diag(m)))


def test_one_equation_at_a_time_and_none_is_the_default():
    car = h20_44()
    _, c_ok, k_ok = half_car_matrices(car)
    _, c1, k1 = h.printed_half_car_matrices(car, eq1=True, eq4=False)
    _, c4, k4 = h.printed_half_car_matrices(car, eq1=False, eq4=True)
    _, c0, k0 = h.printed_half_car_matrices(car, eq1=False, eq4=False)
    assert np.array_equal(k0, k_ok) and np.array_equal(c0, c_ok)
    assert np.array_equal(c1, c_ok) and not np.array_equal(k1[0], k_ok[0])
    assert np.array_equal(k1[1:], k_ok[1:])
    assert np.array_equal(k4[:3], k_ok[:3]) and not np.array_equal(k4[3], k_ok[3])


def test_printed_matrices_variant_is_the_default_vehicle():
    """The paper's eqs. 8-9 are the correct matrices: the 'correct' variant uses
    ``vehicle.half_car_matrices`` unchanged."""
    car = h20_44()
    for a, b in zip(vehicle_matrices(HYPOTHESES["correct"], car), half_car_matrices(car)):
        assert np.array_equal(a, b)


@pytest.fixture(scope="module")
def runs():
    base = teesta()
    seeds = realisation_seeds(2021, 3)
    names = ("correct", "inertia", "eqs-printed", "rows-shifted", "no-bridge-r",
             "over-6.1mm", "rest-at-entrance")
    return base, seeds, {n: h.run_hypothesis(base, HYPOTHESES[n], seeds, speeds=(100.0,))[100.0]
                         for n in names}


def test_correct_variant_reproduces_the_study_solver(runs):
    base, seeds, res = runs
    s = h.hypothesis_scenario(base, HYPOTHESES["correct"], 100.0)
    assert s.road.road_class == "A-B" and s.road == replace(base.road, road_class="A-B")
    mx = simulate_seeds(s, seeds, output="maxima", workers=1)
    sta = static_crossing(crossing(s))
    im, fi = mx.impact_factors(sta), mx.contact_force_increase()
    r = res["correct"]
    for w in ("front", "rear"):
        np.testing.assert_allclose(r[f"im_{w}"], im[w], rtol=0, atol=1e-10)
        np.testing.assert_allclose(r[f"force_{w}"], fi[w], rtol=0, atol=1e-10)
    np.testing.assert_allclose(r["im_midspan"], im["midspan"], rtol=0, atol=1e-10)


def test_inertia_coupling_of_eq26_is_the_same_system(runs):
    _, _, res = runs
    for q in ("im_front", "im_rear", "force_front", "force_rear"):
        np.testing.assert_allclose(res["inertia"][q], res["correct"][q], rtol=0, atol=1e-9)


def test_variants_change_the_numbers_they_claim_to(runs):
    _, _, res = runs
    ok = res["correct"]
    for name in ("eqs-printed", "rows-shifted", "no-bridge-r"):
        assert np.max(np.abs(res[name]["im_front"] - ok["im_front"])) > 1e-3, name
    # the road input one row up: the axles no longer follow the road under them
    assert np.all(res["rows-shifted"]["force_front"] > ok["force_front"] + 0.3)
    # no road term in the bridge rows: the forces of eqs. 20-21 barely change, the
    # deck response does
    np.testing.assert_allclose(res["no-bridge-r"]["force_front"], ok["force_front"], atol=0.02)
    # dividing by 6.1 mm: the same runs, another denominator
    np.testing.assert_allclose(1 + res["over-6.1mm"]["im_front"],
                               ok["deflection_front"] / 6.1e-3, rtol=1e-12)
    assert np.all(res["over-6.1mm"]["im_front"] > ok["im_front"])


def test_rest_start_differs_from_equilibrium_start(runs):
    _, _, res = runs
    assert res["rest-at-entrance"]["static"]["front"] == pytest.approx(
        res["correct"]["static"]["front"], rel=1e-3)
    assert not np.allclose(res["rest-at-entrance"]["force_front"],
                           res["correct"]["force_front"], atol=1e-4)


def test_time_step_of_one_element_per_step():
    base = teesta()
    for n in (10, 20):
        s = h.hypothesis_scenario(base, HYPOTHESES[f"dt-dL/v-{n}"], 100.0)
        assert s.bridge.elements == n
        assert s.run.time_step == pytest.approx(s.bridge.span / n / s.run.speed, rel=1e-9)
    s = h.hypothesis_scenario(base, HYPOTHESES["band-L100-B0.01"], 80.0)
    assert s.road.wavenumber_min == pytest.approx(0.01)
    assert s.road.wavenumber_max == pytest.approx(100.0)
    p = h.hypothesis_scenario(base, HYPOTHESES["paper-compatible"], 80.0)
    assert p.run.static_loads == "sprung-only" and p.bridge.modes == 2


def test_cli_writes_the_hypotheses(tmp_path):
    from vbi_cosim.cli.main import main
    cfg = tmp_path / "study.toml"
    cfg.write_text(study_toml(speeds_kmh=[80], classes=["A-B"], realisations=2,
                              cosim=False, paper_variant=False))
    out = tmp_path / "out"
    assert main(["study", "--config", str(cfg), "--out", str(out), "--workers", "1",
                 "--quiet", "--paper-hypotheses", "2"]) == 0
    report = (out / "report.md").read_text()
    assert "## Hypotheses for the remaining gap" in report
    assert report.index("## Hypotheses") < report.index("## The paper's Tables 2-8")
    assert (out / "hypotheses.md").read_text() in report
    assert not [p for p in os.listdir(out) if p.endswith(".tmp")]
    with open(out / "tables" / "hypotheses.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert {r["variant"] for r in rows} == {v.name for v in h.HYPOTHESES}
    assert len(rows) == len(h.HYPOTHESES) * 4 * 4
    assert all(np.isfinite(float(r["mean_pct"])) for r in rows)
