"""Batched load effects (mode-acceleration corrected) against the monolithic run
with ``load_effects.crossing_load_effects``, realisation by realisation."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from batched_helpers import with_contact
from scenario_helpers import results_close, short
from vbi_cosim import montecarlo
from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.load_effects import crossing_load_effects
from vbi_cosim.core.modal import modal_basis
from vbi_cosim.core.monolithic import simulate_vbi, static_crossing
from vbi_cosim.core.presets import continuous_3, teesta
from vbi_cosim.core.road import random_profiles


def reference(scenario, seed, basis):
    """(effect histories, points entry) of the monolithic run of one seed."""
    s = dataclasses.replace(scenario, road=dataclasses.replace(scenario.road, seed=seed))
    c = crossing(s, basis=basis)
    dyn, _, points = crossing_load_effects(c, simulate_vbi(c), static_crossing(c))
    return dyn, points


def fixed_ends():
    """continuous-3 fixed at both ends (moments at the ends, a wheel at x = 0 on a
    support with no deflection and no slope)."""
    s = continuous_3()
    return dataclasses.replace(s, bridge=dataclasses.replace(
        s.bridge, end_supports=("fixed", "fixed")))


@pytest.mark.parametrize("make, road_class", [(continuous_3, "A-B"), (continuous_3, "C-D"),
                                              (teesta, "B-C"), (fixed_ends, "B-C")])
def test_batched_effect_maxima_equal_monolithic(make, road_class):
    base = with_contact(short(make(), road_class=road_class, speed_kmh=70.0, modes=8),
                        "linear")
    basis = modal_basis(base.bridge)
    seeds = [1, 6, 13]
    maxima, series = montecarlo.simulate_maxima_and_series(
        base, random_profiles(base.road, seeds), seeds=seeds, basis=basis, group=2,
        n_series=2)
    assert maxima.effects
    for i, seed in enumerate(seeds):
        dyn, points = reference(base, seed, basis)
        for name, got in maxima.effects.items():
            point, effect = name.rsplit("_", 1)
            scale = np.abs(dyn[name]).max()
            assert got.shape == (len(seeds), 2)
            assert abs(got[i, 0] - points[point][effect]["max"]) <= 1e-10 * scale, name
            assert abs(got[i, 1] - points[point][effect]["min"]) <= 1e-10 * scale, name
        if i < len(series):
            results_close(series[i], dyn, tol=1e-10)


def test_continuous_3_full_results_carry_the_effects():
    base = with_contact(short(continuous_3(), road_class="A-B", modes=8), "linear")
    basis = modal_basis(base.bridge)
    got = montecarlo.simulate_results(base, random_profiles(base.road, [4]), seeds=[4],
                                      basis=basis)
    dyn, _ = reference(base, 4, basis)
    assert set(got[0].keys()) == set(dyn.keys())
    results_close(got[0], dyn)


def test_default_teesta_effects_mode_acceleration_matches():
    """The bench's kinematics (10 modes, dt = 1 ms, approach on the vehicle rows,
    blocks of several steps) with the effects as output rows."""
    base = with_contact(dataclasses.replace(teesta(), road=dataclasses.replace(
        teesta().road, road_class="A-B")), "linear")
    basis = modal_basis(base.bridge)
    maxima = montecarlo.simulate_maxima(base, random_profiles(base.road, [3]), seeds=[3],
                                        basis=basis)
    dyn, points = reference(base, 3, basis)
    assert set(maxima.effects) == {"midspan_1_deflection", "midspan_1_moment",
                                   "support_0_reaction", "support_1_reaction"}
    for name, got in maxima.effects.items():
        point, effect = name.rsplit("_", 1)
        scale = np.abs(dyn[name]).max()
        assert abs(got[0, 0] - points[point][effect]["max"]) <= 1e-10 * scale, name
        assert abs(got[0, 1] - points[point][effect]["min"]) <= 1e-10 * scale, name


def test_imported_modes_effects_are_the_plain_modal_sums(tmp_path):
    """A modes file (our continuous-3 beam written out, with its modal moments over
    the first pier): no static flexibility, so the batched effects are the plain
    modal sums, as ``crossing_load_effects`` gives them."""
    from vbi_cosim.core import beam
    from vbi_cosim.core.load_effects import load_effects
    from vbi_cosim.core.modes_file import write_modes
    base = with_contact(short(continuous_3(), road_class="B-C", modes=6), "linear")
    basis = modal_basis(base.bridge)
    mesh = beam.mesh(base.bridge)
    beam_effects = load_effects(base.bridge, basis)
    moment = beam_effects.modal[beam_effects.keys.index(("support_1", "moment"))]
    path = tmp_path / "modes.csv"
    write_modes(path, mesh.nodes, basis.frequencies_hz, base.bridge.damping_ratio,
                basis.nodal[0::2], basis.nodal[1::2],
                moments={"support_1": (base.bridge.supports[1], moment)})
    scenario = dataclasses.replace(base, bridge=dataclasses.replace(
        base.bridge, modes_file=str(path), flexural_rigidity=None))
    imported = modal_basis(scenario.bridge)
    maxima = montecarlo.simulate_maxima(scenario, random_profiles(base.road, [5]), seeds=[5],
                                        basis=imported)
    dyn, points = reference(scenario, 5, imported)
    assert "support_1_moment" in maxima.effects and "support_0_reaction" not in maxima.effects
    for name, got in maxima.effects.items():
        point, effect = name.rsplit("_", 1)
        scale = np.abs(dyn[name]).max()
        assert abs(got[0, 0] - points[point][effect]["max"]) <= 1e-10 * scale, name
        assert abs(got[0, 1] - points[point][effect]["min"]) <= 1e-10 * scale, name
