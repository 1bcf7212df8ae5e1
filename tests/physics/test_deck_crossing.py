"""Crossings of a deck with lanes (``Bridge.girders``, ``Bridge.lanes``) against
superposition, the line beam of the summed section, a single girder, and the
batched Monte Carlo against the monolithic solver."""
from dataclasses import replace

import numpy as np
import pytest

from vbi_cosim.core import crossing as crossing_mod
from vbi_cosim.core.grillage import LaneEffects, deck_effects
from vbi_cosim.core.load_effects import crossing_load_effects, effect_arrays, load_effects
from vbi_cosim.core.monolithic import simulate_moving_loads, simulate_vbi, static_crossing
from vbi_cosim.core.params import (Bridge, Girder, Girders, Lane, Road, Run, Scenario,
                                   SprungMass, TrafficVehicle)
from vbi_cosim.core.presets import h20_44, teesta_deck_bridge

L, EI, M = 30.0, 2.0e10, 8000.0


def deck(lanes=(), modes=10, **kw):
    section = dict(count=5, spacing=2.5, flexural_rigidity=EI, mass_per_length=M,
                   slab_flexural_rigidity=2.0e7, torsional_rigidity=1e8,
                   torsional_inertia=2000.0)
    section.update(kw)
    return Girder(spans=(L,), girders=Girders(**section), lanes=lanes, elements=20,
                  modes=modes, damping_ratio=0.02)


def scenario(bridge, traffic, vbi=True, dt=2e-3):
    run = Run(speed=20.0, time_step=dt, vbi=vbi, contact="linear", extra_time=0.0)
    return Scenario(bridge=bridge, vehicle=traffic[0].vehicle, road=Road(approach=5.0),
                    run=run, traffic=tuple(traffic))


def effects_of(s, basis=None, deck_effects=None):
    """(crossing, run, effect arrays) of a scenario; ``basis`` and ``deck_effects``
    (``grillage.deck_effects``) may be reused from a run of the same bridge."""
    c = crossing_mod.crossing(s, basis=basis)
    r = simulate_moving_loads(c) if not s.run.vbi else simulate_vbi(c)
    effects = load_effects(s.bridge, c.basis) if deck_effects is None \
        else LaneEffects(deck_effects, c.basis)
    return c, r, effect_arrays(effects, r)


def test_moving_loads_in_two_lanes_are_the_sum_of_each_lanes_run():
    bridge = deck(lanes=(Lane(-2.0), Lane(3.1)))
    car = h20_44()
    east = TrafficVehicle(car, speed=20.0, lane=0)
    west = TrafficVehicle(car, speed=20.0, lane=1, direction=-1)   # a meeting
    c, both, e_both = effects_of(scenario(bridge, [east, west], vbi=False))
    shared = dict(basis=c.basis, deck_effects=deck_effects(c.basis.modes))
    _, one, e_one = effects_of(scenario(bridge, [east], vbi=False), **shared)
    _, two, e_two = effects_of(scenario(bridge, [west], vbi=False), **shared)
    assert both.t.size == one.t.size == two.t.size
    assert np.allclose(both["q"], one["q"] + two["q"], rtol=0, atol=1e-12 * abs(both["q"]).max())
    for key, value in e_both.items():
        scale = abs(value).max()
        assert np.allclose(value, e_one[key] + e_two[key], rtol=0, atol=1e-10 * scale), key
    # the lanes differ: the eccentric runs load the girders unevenly
    g1, g5 = e_one["girder_1_midspan_1_moment"], e_one["girder_5_midspan_1_moment"]
    assert g1.max() > 3 * g5.max()


def test_rigid_strips_without_torsion_at_the_axis_are_the_line_beam_of_the_summed_section():
    bridge = deck(lanes=(Lane(0.0),), modes=8, slab_flexural_rigidity=1e17,
                  torsional_rigidity=0.0, torsional_inertia=0.0)
    line = Bridge(span=L, flexural_rigidity=5 * EI, mass_per_length=5 * M, elements=20,
                  modes=4, damping_ratio=0.02)
    tv = [TrafficVehicle(h20_44(), speed=20.0)]
    c_deck, r_deck, e_deck = effects_of(scenario(bridge, tv))
    c_line = crossing_mod.crossing(scenario(line, tv))
    r_line = simulate_vbi(c_line)
    line_effects = effect_arrays(load_effects(line, c_line.basis), r_line)
    scale = abs(r_line["midspan_displacement"]).max()
    assert np.allclose(r_deck["midspan_displacement"], r_line["midspan_displacement"],
                       rtol=0, atol=2e-5 * scale)
    for w in ("front", "rear"):
        assert np.allclose(r_deck[f"{w}_force"], r_line[f"{w}_force"], rtol=0,
                           atol=2e-5 * abs(r_line[f"{w}_force"]).max())
    for g in range(1, 6):
        assert np.allclose(e_deck[f"girder_{g}_midspan_1_deflection"],
                           line_effects["midspan_1_deflection"], rtol=0, atol=2e-5 * scale)
    # the girder moments add up to the summed section's (a wheel between two strip
    # lines stands on the middle girder's element, so one girder's moment is the
    # fifth only while no wheel is in the elements next to midspan)
    total = sum(e_deck[f"girder_{g}_midspan_1_moment"] for g in range(1, 6))
    assert np.allclose(total, line_effects["midspan_1_moment"], rtol=0,
                       atol=2e-5 * abs(line_effects["midspan_1_moment"]).max())


def test_a_lane_on_a_girder_line_without_strips_is_that_girder_alone():
    # five independent girders: each line-beam mode five times; keep whole clusters
    bridge = deck(lanes=(Lane(2.5),), modes=15, slab_flexural_rigidity=0.0,
                  torsional_inertia=0.0, twist_fixed_at_supports=True)
    girder = Bridge(span=L, flexural_rigidity=EI, mass_per_length=M, elements=20, modes=3,
                    damping_ratio=0.02)
    tv = [TrafficVehicle(h20_44(), speed=20.0)]
    _, r_deck, e_deck = effects_of(scenario(bridge, tv))
    c_line = crossing_mod.crossing(scenario(girder, tv))
    r_line = simulate_vbi(c_line)
    line_effects = effect_arrays(load_effects(girder, c_line.basis), r_line)
    scale = abs(r_line["midspan_displacement"]).max()
    assert np.allclose(r_deck["midspan_displacement"], r_line["midspan_displacement"],
                       rtol=0, atol=1e-9 * scale)       # the lane's own line: girder 4
    assert np.allclose(e_deck["girder_4_midspan_1_deflection"],
                       line_effects["midspan_1_deflection"], rtol=0, atol=1e-9 * scale)
    assert np.allclose(e_deck["girder_4_midspan_1_moment"], line_effects["midspan_1_moment"],
                       rtol=0, atol=1e-8 * abs(line_effects["midspan_1_moment"]).max())
    for g in (1, 2, 3, 5):
        assert abs(e_deck[f"girder_{g}_midspan_1_deflection"]).max() < 1e-9 * scale


def test_static_girder_moments_are_the_fe_ones_at_any_mode_count():
    """The quasi-static girder moments of a two-mode deck (mode acceleration) are
    those of the full FE static solve; their sum over the girders is the beam
    moment of the axle loads (statics)."""
    bridge = replace(teesta_deck_bridge(elements=20), modes=2)
    s = scenario(bridge, [TrafficVehicle(h20_44(), speed=20.0, lane=0)], vbi=False)
    c = crossing_mod.crossing(s)
    run = simulate_moving_loads(c)
    _, static, points = crossing_load_effects(c, run, static_crossing(c))
    x = c.positions
    loads = c.vehicle.static_loads
    beam = np.where((x >= 0) & (x <= 50.0), np.where(x <= 25.0, x / 2, (50.0 - x) / 2), 0.0)
    total = sum(static[f"girder_{g}_midspan_1_moment"] for g in range(1, 6))
    assert np.allclose(total, beam @ loads, rtol=1e-9, atol=1e-6 * loads.sum())
    assert points["girder_1_midspan_1"]["y_m"] == pytest.approx(-2 * 2.422)
    assert points["girder_1_midspan_1"]["x_m"] == pytest.approx(25.0)


def test_batched_monte_carlo_takes_the_lanes_as_the_monolithic_solver():
    from vbi_cosim.core import road as road_mod
    from vbi_cosim.montecarlo import runs
    car = h20_44()
    rd = Road(road_class="B", seed=0, approach=5.0)
    s = Scenario(bridge=teesta_deck_bridge(elements=20, modes=6), vehicle=car, road=rd,
                 run=Run(speed=20.0, time_step=4e-3, contact="linear", extra_time=0.0),
                 traffic=(TrafficVehicle(car, speed=20.0, lane=0),
                          TrafficVehicle(car, speed=18.0, lane=1, direction=-1)))
    profiles = road_mod.random_profiles(rd, [0, 1])
    batched = runs.simulate_results(s, profiles, seeds=[0, 1])
    for k, profile in enumerate(profiles):
        c = crossing_mod.crossing(replace(s, road=replace(rd, seed=k)), profile=profile)
        one = simulate_vbi(c)
        dyn, _, _ = crossing_load_effects(c, one, static_crossing(c))
        for key in ("girder_1_midspan_1_moment", "girder_5_support_0_reaction",
                    "midspan_displacement"):
            assert np.allclose(batched[k][key], dyn[key], rtol=0,
                               atol=1e-10 * abs(dyn[key]).max()), key


def test_a_vehicle_beyond_the_lanes_and_a_cosimulated_deck_are_refused():
    bridge = deck(lanes=(Lane(-2.0), Lane(2.0)))
    car = h20_44()
    with pytest.raises(ValueError, match=r"traffic\[1\].lane = 2"):
        scenario(bridge, [TrafficVehicle(car, speed=20.0),
                          TrafficVehicle(car, speed=20.0, lane=2)])
    with pytest.raises(ValueError, match="a deck .* runs monolithic only"):
        Scenario(bridge=bridge, vehicle=car, road=Road(), run=Run(speed=20.0, method="cosim"))


def test_static_shares_of_a_rigid_section_are_courbons():
    """One axle over rigid strips: at midspan (a strip line; the time grid puts the
    axle on every node line) the girders share its load as a rigid section does."""
    e = 3.1
    bridge = deck(lanes=(Lane(e),), modes=8, slab_flexural_rigidity=1e17,
                  torsional_rigidity=0.0)                 # Courbon: no torsion
    run = Run(speed=20.0, time_step=0.0075, vbi=False, extra_time=0.0)
    axle = SprungMass(mass=10e3, stiffness=1e6)
    s = Scenario(bridge=bridge, vehicle=axle, road=Road(approach=4.5), run=run)
    c = crossing_mod.crossing(s)
    run = simulate_moving_loads(c)
    _, _, points = crossing_load_effects(c, run, static_crossing(c))
    ys = np.array(bridge.girders.lines)
    for g, y in enumerate(ys, start=1):
        courbon = 1 / 5 + e * y / np.sum(ys**2)
        entry = points[f"girder_{g}_midspan_1"]
        assert entry["moment"]["static_share"] == pytest.approx(courbon, rel=1e-4)
        assert entry["deflection"]["static_share"] == pytest.approx(courbon, rel=1e-4)
        assert entry["y_m"] == pytest.approx(y)
    for effect in ("share", "static_share"):
        total = sum(points[f"girder_{g}_support_0"]["reaction"][effect] for g in range(1, 6))
        assert total == pytest.approx(1.0, rel=1e-12)


def test_lane_midspan_deflection_is_the_lane_lines_deflection_under_the_wheels():
    """The ``lane_<k>_midspan_1`` point is the deck under a wheel of that lane when
    the wheel is at midspan (the same interpolation, two routes: the point's
    functional and the crossing's shapes), here at the time grid's midspan step."""
    bridge = deck(lanes=(Lane(-1.3), Lane(3.7)))
    axle = SprungMass(mass=10e3, stiffness=1e6)
    run = Run(speed=20.0, time_step=0.0075, vbi=True, contact="linear", extra_time=0.0)
    s = Scenario(bridge=bridge, vehicle=axle, road=Road(approach=4.5), run=run,
                 traffic=(TrafficVehicle(axle, speed=20.0, lane=1),))
    c, r, e = effects_of(s)
    i = int(np.argmin(abs(c.positions[:, 0] - L / 2)))
    assert c.positions[i, 0] == pytest.approx(L / 2, abs=1e-9)
    plain = effect_arrays(load_effects(bridge, c.basis), r, corrected=False)
    assert plain["lane_1_midspan_1_deflection"][i] == pytest.approx(
        r[f"{c.vehicle.wheel_names[0]}_displacement"][i], rel=1e-12)
    assert "share" not in crossing_load_effects(c, r, static_crossing(c))[2][
        "lane_1_midspan_1"]["deflection"]


def test_solve_refuses_the_cosimulation_of_a_deck():
    from vbi_cosim.solvers import solve
    s = Scenario(bridge=deck(), vehicle=h20_44(), road=Road(), run=Run(speed=20.0))
    with pytest.raises(ValueError, match="a deck .* runs monolithic only"):
        solve(s, method="cosim")


def test_output_points_of_a_deck_are_its_response_points_with_code_values():
    from vbi_cosim import codes
    from vbi_cosim.core.grillage import response_points
    from vbi_cosim.core.load_effects import output_points
    bridge = deck(lanes=(Lane(1.0),))
    assert output_points(bridge) == response_points(bridge)
    values = codes.effect_code_values(bridge, output_points(bridge), axles=2)
    assert values["girder_3_midspan_1_moment"]["aashto_length_m"] == pytest.approx(L)
    assert "lane_0_midspan_1_deflection" in values
