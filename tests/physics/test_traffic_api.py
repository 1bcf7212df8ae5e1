"""Several vehicles on the deck: what a TrafficVehicle and Scenario.traffic accept,
how the starts resolve, the combined vehicle model, the lane roads, and that one
vehicle given as traffic is today's single-vehicle crossing exactly."""
from dataclasses import replace

import numpy as np
import pytest

from test_planar_vehicle import three_axle_rigid
from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.monolithic import simulate, static_crossing
from vbi_cosim.core.params import Bridge, Road, Run, Scenario, SprungMass, TrafficVehicle
from vbi_cosim.core.presets import eu_5_axle, h20_44, teesta
from vbi_cosim.core.road import lane_road, lane_seed, road_profile
from vbi_cosim.core.unilateral import simulate_vbi_unilateral
from vbi_cosim.core.vehicle import combine, vehicle_model


def small(vehicle=None, **run) -> Scenario:
    b = Bridge(30.0, 6.96e10, 6818.5, elements=12, modes=4)
    v = h20_44() if vehicle is None else vehicle
    return Scenario(b, v, Road(approach=5.0), Run(speed=20.0, time_step=2e-3, **run))


@pytest.mark.parametrize("kwargs, words", [
    (dict(direction=0), "direction = 0: must be +1"),
    (dict(direction=True), "direction = True"),
    (dict(lane=-1), "lane = -1: must be a non-negative integer"),
    (dict(lane=1.5), "lane = 1.5"),
    (dict(start=0.0, headway=10.0), "give start or headway, not both"),
    (dict(speed=0.0), "TrafficVehicle.speed = 0.0"),
    (dict(speed=1e4), "TrafficVehicle.speed = 10000.0"),
    (dict(headway=-3.0), "TrafficVehicle.headway = -3.0"),
    (dict(start=float("nan")), "TrafficVehicle.start = nan"),
])
def test_a_bad_traffic_vehicle_is_refused_naming_the_value(kwargs, words):
    with pytest.raises(ValueError, match=words.replace("+", r"\+")):
        TrafficVehicle(h20_44(), **kwargs)


def test_bad_traffic_of_a_scenario_is_refused_naming_the_value():
    s = small()
    truck = s.vehicle
    with pytest.raises(ValueError, match="must be traffic\\[0\\].vehicle"):
        replace(s, traffic=(TrafficVehicle(SprungMass(1e4, 1e6)),))
    with pytest.raises(ValueError, match="headway = 3.0: must exceed the wheelbase"):
        replace(s, traffic=(TrafficVehicle(truck), TrafficVehicle(truck, headway=3.0)))
    with pytest.raises(ValueError, match="headway = 20.0: no previous vehicle in lane 1"):
        replace(s, traffic=(TrafficVehicle(truck), TrafficVehicle(truck, lane=1, headway=20.0)))
    with pytest.raises(ValueError, match="give its start or headway"):
        replace(s, traffic=(TrafficVehicle(truck), TrafficVehicle(truck)))
    with pytest.raises(ValueError, match="traffic\\[1\\].vehicle wheelbase"):
        replace(s, traffic=(TrafficVehicle(truck), TrafficVehicle(
            replace(truck, rear_axle_distance=40.0), lane=1)))
    with pytest.raises(ValueError, match="has left the deck at t = 0"):
        replace(s, traffic=(TrafficVehicle(truck, direction=-1, start=-10.0),))
    with pytest.raises(ValueError, match="Scenario.traffic = 3"):
        replace(s, traffic=3)
    with pytest.raises(ValueError, match="a sprung mass runs monolithic only"):
        replace(s, run=replace(s.run, method="cosim"), vehicle=SprungMass(1e4, 1e6))


def test_starts_resolve_per_lane_and_direction():
    s = small()
    truck, L, a = s.vehicle, s.bridge.span, s.road.approach
    s = replace(s, traffic=(
        TrafficVehicle(truck),
        TrafficVehicle(truck, headway=12.0, speed=15.0),
        TrafficVehicle(truck, direction=-1, lane=1),
        TrafficVehicle(truck, direction=-1, lane=1, headway=9.0),
        TrafficVehicle(truck, lane=1, start=-2.0)))
    v = s.vehicles
    assert [tv.start for tv in v] == [-a, -a - 12.0, L + a, L + a + 9.0, -2.0]
    assert [tv.speed for tv in v] == [20.0, 15.0, 20.0, 20.0, 20.0]
    assert all(tv.headway is None for tv in v)
    assert s.vehicle is truck
    # without traffic: one vehicle at Run.speed from -approach
    (one,) = small().vehicles
    assert (one.start, one.speed, one.direction, one.lane) == (-a, 20.0, 1, 0)


def test_the_run_lasts_until_the_last_axle_of_every_vehicle_has_left():
    s = small()
    truck, L, a = s.vehicle, s.bridge.span, s.road.approach
    slow = replace(s, traffic=(TrafficVehicle(truck),
                               TrafficVehicle(truck, speed=10.0, direction=-1, lane=1)))
    c = crossing(slow)
    # the slow one travels L + a + wheelbase at 10 m/s
    expected = (L + a + truck.wheelbase) / 10.0
    assert c.t[-1] == pytest.approx(expected, abs=s.run.time_step)
    x_last = c.positions[-1, c.vehicle_wheels[1]]
    assert x_last[-1] <= 1e-9 and x_last[-1] > -s.run.time_step * 10.0
    # the time-step checks use the fastest wheel on the span
    with pytest.raises(ValueError, match="time a wheel spends on Bridge.span"):
        replace(s, run=replace(s.run, time_step=0.05),
                traffic=(TrafficVehicle(truck, speed=1.0),
                         TrafficVehicle(truck, speed=70.0, lane=1)))


def test_combined_model_is_block_diagonal_with_prefixed_names():
    a, b = vehicle_model(h20_44()), vehicle_model(eu_5_axle())
    m = combine((a, b), ("v1_", "v2_"))
    assert m.wheel_names == ("v1_front", "v1_rear") + tuple(f"v2_axle{i}" for i in range(1, 6))
    assert m.dof_names[:4] == ("v1_y_s", "v1_theta", "v1_y_t1", "v1_y_t2")
    n = a.n_dof
    for name in ("mass", "damping", "stiffness"):
        full = getattr(m, name)
        assert np.array_equal(full[:n, :n], getattr(a, name))
        assert np.array_equal(full[n:, n:], getattr(b, name))
        assert not np.any(full[:n, n:]) and not np.any(full[n:, :n])
    assert np.array_equal(m.contact_dof, np.concatenate([a.contact_dof, b.contact_dof + n]))
    assert np.array_equal(m.static_loads, np.concatenate([a.static_loads, b.static_loads]))
    assert combine((a,), ("",)) is a


def test_crossing_slices_name_each_vehicle():
    s = small()
    truck = s.vehicle
    s = replace(s, traffic=(TrafficVehicle(truck), TrafficVehicle(SprungMass(8000.0, 2e6),
                                                                  direction=-1, lane=1)))
    c = crossing(s)
    assert c.vehicle_dofs == (slice(0, 4), slice(4, 5))
    assert c.vehicle_wheels == (slice(0, 2), slice(2, 3))
    assert c.vehicle.wheel_names == ("v1_front", "v1_rear", "v2_front")
    assert np.array_equal(c.wheel_speed, [20.0, 20.0, -20.0])
    info = simulate(s, c).info["vehicles"]
    assert [(v["direction"], v["lane"], v["wheel_names"]) for v in info] == [
        (1, 0, ["v1_front", "v1_rear"]), (-1, 1, ["v2_front"])]
    assert info[1]["start"] == s.bridge.span + s.road.approach


def test_lane_roads():
    road = Road(road_class="A-B", seed=7)
    assert lane_road(road, 0) is road
    one = lane_road(road, 1)
    assert one.seed == int(np.random.SeedSequence([7, 1]).generate_state(1)[0]) >> 1
    assert replace(one, seed=7) == road
    assert lane_road(road, 2).seed not in (7, one.seed)
    assert lane_seed(7, 1) == one.seed and lane_seed(7, 0) == 7
    with pytest.raises(ValueError, match="lane = -1"):
        lane_road(road, -1)


def test_lane_seeds_fit_an_fmi_integer():
    """A lane's seed is a RoadProfile FMU parameter of FMI type Integer (signed 32
    bits): every derived lane seed fits, also from the study's 32-bit road seeds."""
    seeds = [int(np.random.SeedSequence([2021, i]).generate_state(1)[0]) for i in range(200)]
    lanes = [lane_seed(s, k) for s in seeds for k in (1, 2, 3)]
    assert max(seeds) >= 2**31                    # the base seeds would not all fit
    assert 0 <= min(lanes) and max(lanes) <= 2**31 - 1
    assert len(set(lanes)) == len(lanes)


@pytest.mark.parametrize("vehicle, contact", [(h20_44(), "linear"),
                                              (three_axle_rigid(), "linear"),
                                              (h20_44(), "unilateral")])
def test_one_vehicle_as_traffic_is_the_single_vehicle_crossing_exactly(vehicle, contact):
    s = small(vehicle)
    s = replace(s, road=replace(s.road, road_class="C-D" if contact == "linear" else "E-F",
                                seed=3))
    t = replace(s, traffic=(TrafficVehicle(vehicle),))
    for vbi in (True, False):
        a, b = (replace(x, run=replace(x.run, vbi=vbi)) for x in (s, t))
        if contact == "unilateral":
            if not vbi:
                continue
            ra, rb = simulate_vbi_unilateral(crossing(a)), simulate_vbi_unilateral(crossing(b))
            assert ra.info["lift_offs"] > 0              # the case switches
        else:
            ra, rb = simulate(a), simulate(b)
        assert set(ra.keys()) == set(rb.keys())
        for name in ra.keys():
            assert np.array_equal(ra[name], rb[name]), name
    sa, sb = static_crossing(crossing(s)), static_crossing(crossing(t))
    assert np.array_equal(sa.midspan_displacement, sb.midspan_displacement)


def test_teesta_with_one_traffic_vehicle_keeps_its_step_count():
    s = teesta()
    t = replace(s, traffic=(TrafficVehicle(s.vehicle),))
    assert crossing(s).t.size == crossing(t).t.size
    assert road_profile(t.road).elevation_samples.size > 0
