"""The batched Monte Carlo for any truck, several vehicles and unilateral tyres,
against the monolithic solvers realisation by realisation."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from batched_helpers import monolithic_with_effects, with_contact, with_seed
from scenario_helpers import results_close, short
from vbi_cosim import montecarlo
from vbi_cosim.metrics import deflection_maxima, force_maxima
from vbi_cosim.core.modal import modal_basis
from vbi_cosim.core.params import TrafficVehicle
from vbi_cosim.core.presets import h20_44, teesta, vehicle_preset
from vbi_cosim.core.road import random_profiles


def assert_maxima_equal(maxima, i, one, tol=1e-10):
    """Realisation i of ``maxima`` against the run ``one`` (with effect arrays)."""
    dm, fm = deflection_maxima(one), force_maxima(one)
    assert maxima.midspan[i] == pytest.approx(dm["midspan"], rel=tol)
    for w in maxima.wheel_names:
        assert maxima.deflection[w][i] == pytest.approx(dm[w], rel=tol), w
        assert maxima.force[w][i] == pytest.approx(fm[w], rel=tol), w
    for name, ext in maxima.effects.items():
        scale = np.abs(one[name]).max()
        assert abs(ext[i, 0] - one[name].max()) <= tol * scale, name
        assert abs(ext[i, 1] - one[name].min()) <= tol * scale, name


def check_against_monolithic(base, seeds, unilateral=False, n_series=2):
    basis = modal_basis(base.bridge)
    maxima, series = montecarlo.simulate_maxima_and_series(
        base, random_profiles(base.road, seeds), seeds=seeds, basis=basis, group=2,
        n_series=n_series)
    runs = [monolithic_with_effects(with_seed(base, s), unilateral=unilateral, basis=basis)
            for s in seeds]
    for i, one in enumerate(runs):
        assert_maxima_equal(maxima, i, one)
        if i < len(series):
            results_close(series[i], one, tol=1e-10)
    return maxima, series, runs


@pytest.mark.parametrize("name", ["eu-5-axle", "hs20-44"])
def test_any_truck_batched_equals_monolithic(name):
    """Tractor-semitrailers (pin constraint, 3 or 5 axles, tyre damping for the
    eu-5-axle: the r' input and the deck-rate term)."""
    base = with_contact(dataclasses.replace(short(teesta(), road_class="B-C", speed_kmh=70.0),
                                            vehicle=vehicle_preset(name)), "linear")
    maxima, _, runs = check_against_monolithic(base, [2, 7, 8])
    assert len(maxima.wheel_names) == (5 if name == "eu-5-axle" else 3)
    full = montecarlo.simulate_results(base, random_profiles(base.road, [7]), seeds=[7])
    results_close(full[0], runs[1])


def traffic(base, *vehicles):
    return dataclasses.replace(base, vehicle=vehicles[0].vehicle, traffic=tuple(vehicles))


def test_convoy_and_meeting_batched_equals_monolithic():
    """A convoy in lane 0 and a truck in lane 1 toward -x: shared kinematics,
    each lane its own roughness, the signed deck-rate term of the damped tyres."""
    base = with_contact(short(teesta(), road_class="B-C", speed_kmh=60.0), "linear")
    truck = vehicle_preset("eu-5-axle")
    scenario = traffic(base, TrafficVehicle(truck),
                       TrafficVehicle(h20_44(), headway=25.0),
                       TrafficVehicle(truck, direction=-1, lane=1, speed=15.0, start=65.0))
    maxima, series, runs = check_against_monolithic(scenario, [3, 4])
    assert maxima.wheel_names[0] == "v1_axle1" and len(maxima.wheel_names) == 12
    full = montecarlo.simulate_results(scenario, random_profiles(base.road, [4]), seeds=[4])
    results_close(full[0], runs[1])


def test_traffic_in_other_lanes_needs_seeds():
    base = with_contact(short(teesta(), road_class="B-C"), "linear")
    scenario = traffic(base, TrafficVehicle(h20_44()),
                       TrafficVehicle(h20_44(), direction=-1, lane=1, start=65.0))
    with pytest.raises(ValueError, match="pass seeds="):
        montecarlo.simulate_maxima(scenario, random_profiles(base.road, [1, 2]))


def count_unilateral_runs(monkeypatch):
    calls = []
    real = montecarlo.runs.simulate_vbi_unilateral

    def counting(c, **options):
        calls.append(c.scenario.road.seed)
        return real(c, **options)

    monkeypatch.setattr(montecarlo.runs, "simulate_vbi_unilateral", counting)
    return calls


def test_unilateral_reruns_the_realisations_that_lift_off(monkeypatch):
    """Class D-E at 100 km/h throws the half-car's wheels: those realisations are
    the unilateral solver's runs; the linear lift-off and the count are kept."""
    base = with_contact(short(teesta(), road_class="D-E", speed_kmh=100.0), "unilateral")
    seeds = [1, 2, 5]
    linear = montecarlo.simulate_maxima(with_contact(base, "linear"),
                                        random_profiles(base.road, seeds), seeds=seeds,
                                        group=2)
    calls = count_unilateral_runs(monkeypatch)
    maxima, _, runs = check_against_monolithic(base, seeds, unilateral=True)
    lifted = [s for s, lift in zip(seeds, linear.lift_off) if lift]
    assert lifted and calls == lifted
    assert maxima.contact == "unilateral"
    for i, one in enumerate(runs):
        assert maxima.lift_offs[i] == one.info["lift_offs"]
        assert bool(maxima.lift_off[i]) == (one.info["lift_offs"] > 0)
    assert np.all(maxima.lift_offs[linear.lift_off] > 0)
    assert np.all(linear.lift_offs[linear.lift_off] > 0)


def test_unilateral_leaves_runs_without_lift_off_untouched(monkeypatch):
    """Class A-B: no wheel lifts off, nothing is re-run, the maxima are the linear
    march's bit for bit and the unilateral solver's to round-off."""
    base = with_contact(short(teesta(), road_class="A-B", speed_kmh=100.0), "unilateral")
    seeds = [1, 2]
    linear = montecarlo.simulate_maxima(with_contact(base, "linear"),
                                        random_profiles(base.road, seeds), seeds=seeds,
                                        group=2)
    calls = count_unilateral_runs(monkeypatch)
    maxima, series, runs = check_against_monolithic(base, seeds, unilateral=True)
    assert calls == [] and not maxima.lift_off.any() and not maxima.lift_offs.any()
    np.testing.assert_array_equal(maxima.midspan, linear.midspan)
    for k, v in linear.effects.items():
        np.testing.assert_array_equal(maxima.effects[k], v)
    assert series[0].info["contact"] == "unilateral" and "front_contact" in series[0].keys()
