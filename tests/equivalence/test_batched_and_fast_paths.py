"""The fast solvers give the reference numbers (to round-off); no timing here."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from batched_helpers import monolithic_with_effects, with_contact
from scenario_helpers import relative_error, results_close, short
from vbi_cosim.montecarlo import operators as batch_operators, seeds as batched
from vbi_cosim import metrics, montecarlo
from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.modal import modal_basis
from vbi_cosim.core.monolithic import (integrate_vbi, integrate_vbi_reference, simulate_vbi,
                                  static_crossing)
from vbi_cosim.core.params import SprungMass
from vbi_cosim.core.presets import teesta
from vbi_cosim.core.road import random_profile, random_profiles


def seeded(scenario, seeds):
    return random_profiles(scenario.road, seeds)


# The reference itself moves by ~1e-11 (displacements) and ~1e-10 (accelerations of
# the highest modes) under a mathematically neutral change of the linear solve, so
# these are round-off bounds, not model tolerances.
TOL = {"z": 1e-10, "zd": 1e-10, "zdd": 1e-9}


@pytest.mark.parametrize("road_class, seed", [("none", 0), ("A-B", 1), ("C-D", 7)])
def test_integrate_vbi_matches_reference_loop_half_car(road_class, seed):
    c = crossing(short(teesta(), road_class=road_class, seed=seed))
    fast, ref = integrate_vbi(c), integrate_vbi_reference(c)
    for name, a, b in zip(("z", "zd", "zdd"), fast, ref):
        assert a.shape == b.shape
        assert relative_error(a, b) < TOL[name], name


def test_integrate_vbi_matches_reference_with_contact_damping():
    """Sprung mass with a damper: C(t) varies and r' enters the load."""
    s = dataclasses.replace(short(teesta(), road_class="B", seed=3, speed_kmh=60.0),
                            vehicle=SprungMass(mass=20000.0, stiffness=1.0e6, damping=2.0e4))
    c = crossing(s)
    for name, a, b in zip(("z", "zd", "zdd"), integrate_vbi(c), integrate_vbi_reference(c)):
        assert relative_error(a, b) < TOL[name], name


def test_integrate_vbi_default_teesta_matches_reference():
    c = crossing(dataclasses.replace(teesta(), road=dataclasses.replace(
        teesta().road, road_class="A-B", seed=5)))
    fast, ref = integrate_vbi(c), integrate_vbi_reference(c)
    for name, a, b in zip(("z", "zd", "zdd"), fast, ref):
        assert relative_error(a, b) < TOL[name], name


@pytest.mark.parametrize("road_class", ["A-B", "C-D"])
@pytest.mark.parametrize("workers", [1, 2])
def test_batched_results_equal_one_at_a_time(road_class, workers):
    base = with_contact(short(teesta(), road_class=road_class), "linear")
    seeds = [0, 3, 11, 12, 40]
    got = montecarlo.simulate_results(base, seeded(base, seeds), seeds=seeds, group=2,
                                      workers=workers)
    static = static_crossing(crossing(base))
    assert len(got) == len(seeds)
    for seed, r in zip(seeds, got):
        s = dataclasses.replace(base, road=dataclasses.replace(base.road, seed=seed))
        one = monolithic_with_effects(s)
        assert set(r.keys()) == set(one.keys())
        results_close(r, one)
        assert r.info["seed"] == seed
        a, b = metrics.summary(r, static), metrics.summary(one, static)
        for k, v in b["impact_factor"].items():
            assert a["impact_factor"][k] == pytest.approx(v, rel=1e-10, abs=1e-12)


@pytest.mark.parametrize("road_class", ["A-B", "B-C", "D-E"])
def test_batched_series_and_maxima_equal_one_at_a_time(road_class):
    base = with_contact(short(teesta(), road_class=road_class, speed_kmh=60.0), "linear")
    seeds = [2, 5, 9]
    series = montecarlo.simulate_series(base, seeded(base, seeds), seeds=seeds, group=2)
    maxima = montecarlo.simulate_maxima(base, seeded(base, seeds), seeds=seeds, group=2)
    static = static_crossing(crossing(base))
    im = maxima.impact_factors(static)
    cfi = maxima.contact_force_increase()
    assert len(maxima) == len(seeds) and maxima.seeds == tuple(seeds)
    for i, seed in enumerate(seeds):
        s = dataclasses.replace(base, road=dataclasses.replace(base.road, seed=seed))
        one = monolithic_with_effects(s)
        results_close(series[i], one)
        ref = metrics.summary(one, static)
        got = metrics.summary(series[i], static)
        for k, v in ref["impact_factor"].items():
            assert got["impact_factor"][k] == pytest.approx(v, rel=1e-10, abs=1e-12)
            assert im[k][i] == pytest.approx(v, rel=1e-10, abs=1e-12)
        for k, v in ref["contact_force_increase"].items():
            assert cfi[k][i] == pytest.approx(v, rel=1e-10, abs=1e-12)
        assert bool(maxima.lift_off[i]) == ref["wheel_lift_off"] == got["wheel_lift_off"]
        negative = np.column_stack([one[f"{w}_force"] < 0.0 for w in maxima.wheel_names])
        goes_negative = negative[0].sum() + (negative[1:] & ~negative[:-1]).sum()
        assert maxima.lift_offs[i] == goes_negative


def test_batched_with_contact_damping_and_given_profiles():
    base = with_contact(dataclasses.replace(
        short(teesta(), road_class="C", speed_kmh=50.0),
        vehicle=SprungMass(mass=15000.0, stiffness=8e5, damping=1.5e4)), "linear")
    profiles = [random_profile(dataclasses.replace(base.road, seed=s)) for s in (1, 2, 3)]
    got = montecarlo.simulate_series(base, profiles, basis=modal_basis(base.bridge))
    for p, r in zip(profiles, got):
        results_close(r, monolithic_with_effects(base, profile=p))


def test_batched_moving_loads_and_the_dispatcher_of_output_kinds():
    base = dataclasses.replace(short(teesta(), road_class="A-B"),
                               run=dataclasses.replace(short(teesta()).run, vbi=False))
    got = batched.simulate_seeds(base, [1, 2])
    assert [r.info["seed"] for r in got] == [1, 2]
    maxima = batched.simulate_seeds(base, [1, 2], output="maxima")
    np.testing.assert_array_equal(maxima.midspan, np.full(2, -got[0].midspan_displacement.min()))
    with pytest.raises(ValueError, match="output"):
        batched.simulate_seeds(base, [1], output="everything")
    with pytest.raises(ValueError, match="seeds"):
        montecarlo.simulate_maxima(base, seeded(base, [1, 2]), seeds=[1])


def test_shared_operators_across_road_classes_and_maxima_series():
    """One ``share`` dict across road classes and the smooth deck of one speed: the
    operators are built once (reused), the numbers are those of separate batches,
    and "maxima+series" is "maxima" plus the "series" of the first realisations."""
    basis = modal_basis(short(teesta()).bridge)
    seeds = [3, 4, 8]
    share = {}
    built = []
    real = batch_operators.BatchOperators.__init__

    def counting(self, c):
        built.append(c.scenario.road.road_class)
        real(self, c)

    for road_class in ("A-B", "D-E", "none"):
        base = short(teesta(), road_class=road_class, speed_kmh=70.0)
        profiles = seeded(base, seeds)
        alone_series = montecarlo.simulate_series(base, profiles, seeds=seeds, group=2,
                                                  basis=basis, workers=1)
        alone = montecarlo.simulate_maxima(base, profiles, seeds=seeds, basis=basis,
                                           workers=1)
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(batch_operators.BatchOperators, "__init__", counting)
            maxima, first = montecarlo.simulate_maxima_and_series(
                base, profiles, seeds=seeds, basis=basis, workers=1, share=share, n_series=2)
        assert len(first) == 2 and [r.info["seed"] for r in first] == seeds[:2]
        np.testing.assert_array_equal(maxima.midspan, alone.midspan)
        for w in maxima.wheel_names:
            np.testing.assert_array_equal(maxima.deflection[w], alone.deflection[w])
            np.testing.assert_array_equal(maxima.force[w], alone.force[w])
        for a, b in zip(first, alone_series):
            for name in ("midspan_displacement", "front_force", "rear_displacement"):
                np.testing.assert_allclose(a[name], b[name], rtol=0, atol=1e-12 *
                                           np.abs(b[name]).max())
    assert built == ["A-B"]                      # one set of operators for the speed
    other = short(teesta(), road_class="A-B", speed_kmh=50.0)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(batch_operators.BatchOperators, "__init__", counting)
        montecarlo.simulate_maxima(other, seeded(other, seeds), basis=basis, share=share)
    assert built == ["A-B", "A-B"]               # another speed: its own operators


@pytest.mark.parametrize("road_class", ["A-B", "C-D", "none"])
def test_random_profiles_are_random_profile_bit_for_bit(road_class):
    base = short(teesta(), road_class=road_class)
    seeds = [0, 1, 17, 4096]
    got = random_profiles(base.road, seeds)
    for seed, p in zip(seeds, got):
        one = random_profile(dataclasses.replace(base.road, seed=seed))
        assert p.period == one.period
        np.testing.assert_array_equal(p.x, one.x)
        np.testing.assert_array_equal(p.elevation_samples, one.elevation_samples)


def test_batched_maxima_default_teesta_equal_one_at_a_time():
    """The bench's case (10 modes, dt = 1 ms, 80 km/h, approach on the vehicle rows,
    displacement-velocity state): IM and contact-force maxima as ``simulate_vbi``."""
    base = with_contact(dataclasses.replace(teesta(), road=dataclasses.replace(
        teesta().road, road_class="A-B")), "linear")
    basis = modal_basis(base.bridge)
    seeds = [4, 9]
    maxima = montecarlo.simulate_maxima(base, seeded(base, seeds), seeds=seeds, basis=basis,
                                        workers=2, group=1)
    static = static_crossing(crossing(base, basis=basis))
    im, cfi = maxima.impact_factors(static), maxima.contact_force_increase()
    for i, seed in enumerate(seeds):
        s = dataclasses.replace(base, road=dataclasses.replace(base.road, seed=seed))
        ref = metrics.summary(simulate_vbi(crossing(s, basis=basis)), static)
        for k, v in ref["impact_factor"].items():
            assert im[k][i] == pytest.approx(v, rel=1e-10, abs=1e-12), k
        for k, v in ref["contact_force_increase"].items():
            assert cfi[k][i] == pytest.approx(v, rel=1e-10, abs=1e-12), k
        assert bool(maxima.lift_off[i]) == ref["wheel_lift_off"]


@pytest.mark.parametrize("damped", [False, True])
def test_batched_profiles_on_different_grids(damped):
    """Measured-like profiles, each on its own (non-periodic) grid: the road is
    interpolated profile by profile; series and maxima as one at a time."""
    from vbi_cosim.core.road import RoadProfile
    base = with_contact(short(teesta(), road_class="none", speed_kmh=70.0), "linear")
    if damped:
        base = dataclasses.replace(base, vehicle=SprungMass(mass=15000.0, stiffness=8e5,
                                                            damping=1.5e4))
    rng = np.random.default_rng(5)
    profiles = []
    for lo, hi, size in ((-40.0, 80.0, 3001), (-35.0, 90.0, 1777)):
        x = np.linspace(lo, hi, size)
        profiles.append(RoadProfile(x=x, elevation_samples=0.004 * np.sin(0.7 * x)
                                    + 1e-3 * rng.standard_normal(size), period=None))
    basis = modal_basis(base.bridge)
    series = montecarlo.simulate_series(base, profiles, basis=basis)
    maxima = montecarlo.simulate_maxima(base, profiles, basis=basis)
    static = static_crossing(crossing(base, basis=basis))
    im = maxima.impact_factors(static)
    for i, p in enumerate(profiles):
        one = monolithic_with_effects(base, profile=p, basis=basis)
        results_close(series[i], one)
        for k, v in metrics.summary(one, static)["impact_factor"].items():
            assert im[k][i] == pytest.approx(v, rel=1e-10, abs=1e-12), k
