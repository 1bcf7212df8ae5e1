"""Several vehicles against independent truths: linearity and the closed-form series
of moving forces, the VBI limit of vehicles that cannot vibrate (its rate), the
mirror symmetry of two trucks meeting at midspan, the signed speed of a vehicle
travelling toward -x, and the roughness of the lanes."""
from dataclasses import replace

import numpy as np
import pytest

from test_crossing_closed_forms import moving_force_midspan
from test_moving_forces import undamped_beam
from test_planar_vehicle import articulated, three_axle_rigid
from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.monolithic import simulate_moving_loads, simulate_vbi
from vbi_cosim.core.params import (Axle, Body, Bridge, PlanarVehicle, Road, Run, Scenario,
                              TrafficVehicle)
from vbi_cosim.core.presets import h20_44
from vbi_cosim.core.road import lane_road, road_profile
from vbi_cosim.core.unilateral import simulate_vbi_unilateral

L = 50.0
SPEED = 22.0


def traffic_scenario(traffic, vbi=True, road=None, dt=1e-3, bridge=None) -> Scenario:
    traffic = tuple(traffic)
    return Scenario(undamped_beam() if bridge is None else bridge, traffic[0].vehicle,
                    Road(approach=0.0) if road is None else road,
                    Run(speed=SPEED, time_step=dt, vbi=vbi), traffic=traffic)


def convoy_and_oncoming(make_a=three_axle_rigid, make_b=lambda: articulated(1)):
    """Two trucks toward +x (the second 15 m behind the first) and one toward -x
    entering at the right support 5 m later, at another speed."""
    return (TrafficVehicle(make_a(), start=0.0),
            TrafficVehicle(make_b(), headway=15.0),
            TrafficVehicle(make_a(), direction=-1, lane=1, start=L + 5.0, speed=18.0))


def midspan(result, c):
    return result["q"] @ c.basis.shapes(np.array([L / 2]))[0]


def test_moving_forces_of_several_vehicles_are_the_sum_and_the_series():
    traffic = convoy_and_oncoming()
    s = traffic_scenario(traffic, vbi=False, dt=5e-4)
    c = crossing(s)
    total = simulate_moving_loads(c)
    # linearity: each vehicle alone, integrated separately, same time grid
    alone = []
    for tv in s.vehicles:
        one = simulate_moving_loads(crossing(replace(s, vehicle=tv.vehicle, traffic=(tv,))))
        n = min(one.t.size, total.t.size)
        w = np.zeros(total.t.size)
        w[:n] = one.midspan_displacement[:n]
        if one.t.size < total.t.size:       # after it has left: its free vibration
            w[n:] = np.nan
        alone.append(w)
    ok = np.all(np.isfinite(alone), axis=0)
    summed = np.sum(alone, axis=0)[ok]
    scale = np.max(np.abs(total.midspan_displacement))
    assert np.max(np.abs(summed - total.midspan_displacement[ok])) < 1e-10 * scale
    # the closed-form series per axle force, from its entry, while no axle has left;
    # a force entering at the right support toward -x gives the same midspan history
    entries, exits = [], []
    for tv, wheels in zip(s.vehicles, c.vehicle_wheels):
        offsets = c.vehicle.axle_offset[wheels]
        to_entry = -tv.start if tv.direction == 1 else tv.start - L
        entries += [(to_entry + o) / tv.speed for o in offsets]
        exits += [(to_entry + o + L) / tv.speed for o in offsets]
    on = total.t <= min(exits)
    t = total.t[on]
    exact = sum(np.where(t >= t_in, moving_force_midspan(t - t_in, w, s.bridge, v), 0.0)
                for t_in, w, v in zip(entries, c.vehicle.static_loads,
                                      np.abs(c.wheel_speed)))
    err = np.max(np.abs(total.midspan_displacement[on] - exact)) / np.max(np.abs(exact))
    assert err < 2e-3, err
    assert np.count_nonzero(np.array(entries) < t[-1]) == c.vehicle.n_wheels


def scaled_soft(vehicle: PlanarVehicle, eps: float) -> PlanarVehicle:
    """The truck with its suspension springs and dashpots and its axle masses times
    eps, without tyre dashpots."""
    def axle(a: Axle) -> Axle:
        return replace(a, mass=a.mass * eps, suspension_stiffness=a.suspension_stiffness * eps,
                       suspension_damping=a.suspension_damping * eps, tyre_damping=0.0)
    return replace(vehicle, bodies=tuple(
        Body(b.mass, b.pitch_inertia, tuple(axle(a) for a in b.axles)) for b in vehicle.bodies))


def soft_traffic_error(eps: float) -> float:
    traffic = tuple(replace(tv, vehicle=scaled_soft(tv.vehicle, eps))
                    for tv in convoy_and_oncoming())
    c = crossing(traffic_scenario(traffic))
    vbi, ml = simulate_vbi(c), simulate_moving_loads(c)
    scale = np.max(np.abs(ml.midspan_displacement))
    return float(np.max(np.abs(vbi.midspan_displacement - ml.midspan_displacement)) / scale)


def test_vbi_of_soft_light_traffic_tends_to_the_moving_forces_at_first_order():
    """Suspension springs, dashpots and axle masses eps times the trucks': the
    deviation of the contact forces from W, the axle inertia m w'' plus the
    suspension force k_s (y_t - y_s) + c_s (..)', is proportional to eps, so the
    midspan error falls tenfold per decade of eps (observed: 1.8e-2, 2.0e-3,
    2.4e-4 of the peak for eps = 0.1, 0.01, 0.001, ratios 0.11 and 0.125)."""
    errors = [soft_traffic_error(eps) for eps in (1e-1, 1e-2, 1e-3)]
    assert errors[0] < 0.05
    for coarse, fine in zip(errors, errors[1:]):
        assert 0.07 < fine / coarse < 0.14, errors


def meeting(vehicle, vbi=True, road=None):
    """Two identical trucks, opposite directions, lanes 0 and 1, fronts at midspan
    together at t = (approach + L/2) / v."""
    a = 5.0
    return traffic_scenario((TrafficVehicle(vehicle, start=-a),
                             TrafficVehicle(vehicle, direction=-1, lane=1, start=L + a)),
                            vbi=vbi, road=road)


def deflection_at(result, c, x):
    return result["q"] @ c.basis.shapes(np.array([x]))[0]


def test_moving_force_meeting_is_mirror_symmetric_and_twice_one_truck():
    """Identical trucks at one speed from both ends: the loads at every instant are
    mirror images about midspan, so w(x, t) = w(L - x, t) exactly, and the midspan
    history is twice that of one truck (each truck alone gives the same midspan
    history). The history is not symmetric in time about the meeting (the beam's
    free vibration lags the loads), so that is not tested."""
    truck = h20_44()
    s = meeting(truck, vbi=False)
    c = crossing(s)
    r = simulate_moving_loads(c)
    scale = np.max(np.abs(r.midspan_displacement))
    for x in (L / 4, 0.1 * L, 0.37 * L):
        assert np.max(np.abs(deflection_at(r, c, x) - deflection_at(r, c, L - x))) \
            < 1e-9 * scale
    (first, _) = s.vehicles
    one = simulate_moving_loads(crossing(replace(s, traffic=(first,))))
    n = one.t.size
    assert n <= r.t.size
    assert np.max(np.abs(r.midspan_displacement[:n] - 2 * one.midspan_displacement)) \
        < 1e-9 * scale


def test_vbi_meeting_is_mirror_symmetric_and_the_unilateral_solver_agrees():
    """With interaction the trucks feel each other through the deck, but the mirror
    symmetry still holds exactly on a smooth deck: each truck's contact forces are
    the other's, and the deflections at x and L - x are equal. The unilateral solver
    (no wheel lifts off here) gives the linear solver's numbers."""
    truck = h20_44()
    c = crossing(meeting(truck))
    r = simulate_vbi(c)
    scale = np.max(np.abs(r.midspan_displacement))
    assert np.max(np.abs(deflection_at(r, c, 12.0) - deflection_at(r, c, L - 12.0))) \
        < 1e-9 * scale
    for wheel in ("front", "rear"):
        a, b = r[f"v1_{wheel}_force"], r[f"v2_{wheel}_force"]
        assert np.max(np.abs(a - b)) < 1e-9 * np.max(a)
    u = simulate_vbi_unilateral(c)
    assert u.info["lift_offs"] == 0
    assert np.max(np.abs(u.midspan_displacement - r.midspan_displacement)) < 1e-9 * scale
    # the meeting differs from one truck doubled (interaction between the trucks)
    one = simulate_vbi(crossing(replace(c.scenario, traffic=c.scenario.traffic[:1])))
    n = one.t.size
    assert np.max(np.abs(r.midspan_displacement[:n] - 2 * one.midspan_displacement)) \
        > 1e-4 * scale


def test_unilateral_solver_with_several_vehicles_on_rough_lanes():
    truck = h20_44()
    s = meeting(truck, road=Road(road_class="E-F", seed=4, approach=0.0))
    c = crossing(s)
    r = simulate_vbi_unilateral(c)
    names = {e[1] for e in r.info["contact_events"]}
    assert any(n.startswith("v1_") for n in names) and any(n.startswith("v2_") for n in names)
    for name in c.vehicle.wheel_names:
        f, on = r[f"{name}_force"], r[f"{name}_contact"]
        assert np.all(f >= 0.0) and np.all(f[on == 0.0] == 0.0)


def damped_truck() -> PlanarVehicle:
    """The three-axle truck with large tyre dashpots, so the deck-slope term
    c_t v phi' q of the contact velocity matters."""
    v = three_axle_rigid()
    return replace(v, bodies=(replace(v.bodies[0], axles=tuple(
        replace(a, tyre_damping=3e5) for a in v.bodies[0].axles)),))


def test_a_vehicle_toward_minus_x_is_the_mirror_image_of_one_toward_plus_x():
    """On a smooth symmetric deck, a truck entering at x = L toward -x sees the
    mirror image of the crossing toward +x: w_-(x, t) = w_+(L - x, t) and equal
    contact forces. The deck-slope terms of the contact velocity change sign with
    the direction (d/dt phi(x(t)) = dir v phi'); with the unsigned speed the
    mirror breaks, which the last lines check."""
    truck = damped_truck()
    plus = crossing(traffic_scenario((TrafficVehicle(truck, start=-3.0),)))
    minus = crossing(traffic_scenario((TrafficVehicle(truck, direction=-1, start=L + 3.0),)))
    assert np.array_equal(minus.wheel_speed, -plus.wheel_speed)
    rp, rm = simulate_vbi(plus), simulate_vbi(minus)
    scale = np.max(np.abs(rp.midspan_displacement))
    for x in (10.0, 25.0, 31.0):
        assert np.max(np.abs(deflection_at(rm, minus, x) - deflection_at(rp, plus, L - x))) \
            < 1e-9 * scale
    for name in plus.vehicle.wheel_names:
        assert np.max(np.abs(rm[f"{name}_force"] - rp[f"{name}_force"])) \
            < 1e-9 * np.max(rp[f"{name}_force"])
    unsigned = replace(minus, kinematics=replace(minus.kinematics,
                                                 speed=np.abs(minus.kinematics.speed)))
    wrong = simulate_vbi(unsigned)
    assert np.max(np.abs(deflection_at(wrong, minus, 25.0) - rp.midspan_displacement)) \
        > 1e-4 * scale


def test_each_lane_has_its_own_roughness_shared_by_its_vehicles():
    road = Road(road_class="A-B", seed=11, approach=10.0)
    truck = h20_44()
    headway = SPEED * 0.5                   # 0.5 s behind: a whole number of steps
    s = traffic_scenario((TrafficVehicle(truck), TrafficVehicle(truck, lane=1),
                          TrafficVehicle(truck, lane=1, headway=headway)), road=road)
    c = crossing(s)
    lane0, lane1 = road_profile(road), road_profile(lane_road(road, 1))
    assert np.array_equal(c.profile.elevation_samples, lane0.elevation_samples)
    w1, w2, w3 = c.vehicle_wheels
    assert np.array_equal(c.road[:, w1], lane0.elevation(c.positions[:, w1]))
    assert np.array_equal(c.road[:, w2], lane1.elevation(c.positions[:, w2]))
    # lanes 0 and 1 are different realisations: the first two trucks run side by side
    assert np.array_equal(c.positions[:, w1], c.positions[:, w2])
    diff = np.std(c.road[:, w1] - c.road[:, w2])
    assert diff > 0.5 * np.std(c.road[:, w1])
    # the third truck meets the second's road 0.5 s (500 steps) later
    k = 500
    assert np.max(np.abs(c.road[k:, w3] - c.road[:-k, w2])) < 1e-12 * np.max(np.abs(c.road))
    assert np.array_equal(c.wheel_lanes, [0, 0, 1, 1, 1, 1])
    # between steps (the unilateral solver's switching times) the same road
    r, rate = c.road_at(c.positions_at(c.t))
    assert np.array_equal(c.positions_at(c.t), c.positions)
    assert np.array_equal(r, c.road) and np.array_equal(rate, c.road_rate)


def test_road_rate_of_a_vehicle_toward_minus_x_is_the_time_derivative():
    road = Road(road_class="C-D", seed=2, approach=10.0)
    truck = h20_44()
    s = traffic_scenario((TrafficVehicle(truck), TrafficVehicle(truck, direction=-1,
                                                                lane=2)), road=road)
    c = crossing(s)
    t = c.t[100:-100:7] + 0.37 * c.dt          # off the samples of the profile
    delta = 1e-7
    r0, _ = c.road_at(c.positions_at(t))
    r1, _ = c.road_at(c.positions_at(t + delta))
    _, rate = c.road_at(c.positions_at(t))
    fd = (r1 - r0) / delta
    # exact except where a wheel crosses a sample within delta
    close = np.abs(fd - rate) <= 1e-6 * np.max(np.abs(rate))
    assert np.mean(close) > 0.99
    assert np.all(np.sign(c.wheel_speed[2:]) == -1)
