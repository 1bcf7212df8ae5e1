"""Each FMU alone in fmpy.simulate_fmu, against hand-derived values."""
import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from vbi_cosim.fmus import interface

G = 9.81


def test_vehicle_on_rigid_smooth_road_stays_in_static_equilibrium(built):
    res = simulate_fmu(str(built[interface.VEHICLE]), start_time=0.0, stop_time=0.5,
                       step_size=1e-3, output_interval=1e-3,
                       output=["front_contact_force", "rear_contact_force", "y_s", "theta",
                               "y_t1", "y_t2", "front_axle_position",
                               "rear_axle_position"])
    # H20-44: m_s = 17000 kg, m_t1 = 600, m_t2 = 1000, a1 = 3.8 m, a2 = 1.5 m
    w1 = (17000 * 1.5 / 5.3 + 600) * G
    w2 = (17000 * 3.8 / 5.3 + 1000) * G
    assert w1 == pytest.approx(53.09e3, abs=5) and w2 == pytest.approx(129.38e3, abs=5)
    np.testing.assert_allclose(res["front_contact_force"], w1, rtol=1e-12)
    np.testing.assert_allclose(res["rear_contact_force"], w2, rtol=1e-12)
    for dof in ("y_s", "theta", "y_t1", "y_t2"):
        assert np.max(np.abs(res[dof])) < 1e-15
    v = 80 / 3.6
    np.testing.assert_allclose(res["front_axle_position"], -50 + v * res["time"], atol=1e-9)
    np.testing.assert_allclose(res["rear_axle_position"], -55.3 + v * res["time"], atol=1e-9)


def test_bridge_under_constant_midspan_force_settles_to_pl3_48ei(built):
    L, EI, P, modes = 50.0, 6.96e10, 1.0e5, 10
    inputs = np.array([(0.0, L / 2, -10.0, P, 0.0)],
                      dtype=[("time", float), ("front_axle_position", float),
                             ("rear_axle_position", float), ("front_contact_force", float),
                             ("rear_contact_force", float)])
    res = simulate_fmu(str(built[interface.BRIDGE]), start_time=0.0, stop_time=8.0,
                       step_size=5e-3, output_interval=5e-3, input=inputs,
                       start_values={"damping_ratio": 0.7, "modes": modes},
                       output=["midspan_deflection", "front_deflection"])
    exact = P * L**3 / (48 * EI)
    # modal truncation: the static series sum over odd n of 2 P L^3 / (pi^4 EI n^4);
    # keeping modes 1..10 drops the odd n >= 11
    truncation = sum(2 * P * L**3 / (math.pi**4 * EI * n**4)
                     for n in range(modes + 1, 200_001, 2))
    assert truncation / exact == pytest.approx(1.61e-4, rel=0.01)
    w = -res["midspan_deflection"][-1]                        # up positive: w < 0
    assert res["front_deflection"][-1] == res["midspan_deflection"][-1]
    # the FE modes are slightly stiffer than the exact ones: allow 5 % of the
    # truncation on top of it (the transient has decayed to ~1e-10 at 8 s)
    assert exact - 1.05 * truncation <= w <= exact
    assert abs(w - (exact - truncation)) < 0.05 * truncation


def test_road_fmu_reproduces_the_core_profile(built):
    from vbi_cosim.core.params import Road
    from vbi_cosim.core.road import road_profile
    t = np.arange(0, 201) * 0.01
    x = -50 + 22.2 * t
    inputs = np.array(list(zip(t, x, x - 5.3)),
                      dtype=[("time", float), ("front_axle_position", float),
                             ("rear_axle_position", float)])
    res = simulate_fmu(str(built[interface.ROAD]), start_time=0.0, stop_time=2.0,
                       step_size=0.01, output_interval=0.01, input=inputs,
                       start_values={"road_class": "C", "seed": 7},
                       output=["front_elevation", "rear_elevation"])
    profile = road_profile(Road(road_class="C", seed=7))
    # fmpy sets the inputs of time t before doStep(t, h) and records the outputs at
    # t + h without setting them again: row k shows the input position of row k - 1
    xf = -50 + 22.2 * res["time"][:-1]
    np.testing.assert_allclose(res["front_elevation"][1:], profile.elevation(xf),
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(res["rear_elevation"][1:], profile.elevation(xf - 5.3),
                               rtol=0, atol=1e-12)
    assert np.std(res["front_elevation"]) > 1e-4          # really rough (class C)


def test_road_fmu_with_points_gives_its_lane_and_slopes():
    """The RoadProfile FMU of 3 points with slopes, built for lane 1 of a class C
    road (``system_plan.road_parameters``: the lane's seed from ``lane_road``):
    each output is the lane profile's elevation and slope at that point's input
    (one step late in fmpy, as above), and lane 1 is not lane 0."""
    from vbi_cosim.fmus import build, system_plan
    from vbi_cosim.core.params import Road
    from vbi_cosim.core.road import lane_road, road_profile
    road = Road(road_class="C", seed=7)
    spec = system_plan.road_spec(3, True, start=system_plan.road_parameters(road, 1))
    t = np.arange(0, 101) * 0.01
    x = -50 + 22.2 * t
    inputs = np.array(list(zip(t, x, x - 3.0, x - 7.5)),
                      dtype=[("time", float), ("p1_position", float),
                             ("p2_position", float), ("p3_position", float)])
    res = simulate_fmu(str(build.ensure_fmu(spec)), start_time=0.0, stop_time=1.0,
                       step_size=0.01, output_interval=0.01, input=inputs,
                       output=["p1_elevation", "p3_elevation", "p2_slope"])
    lane = road_profile(lane_road(road, 1))
    xf = -50 + 22.2 * res["time"][:-1]
    np.testing.assert_allclose(res["p1_elevation"][1:], lane.elevation(xf), rtol=0, atol=1e-12)
    np.testing.assert_allclose(res["p3_elevation"][1:], lane.elevation(xf - 7.5), rtol=0,
                               atol=1e-12)
    np.testing.assert_allclose(res["p2_slope"][1:], lane.slope(xf - 3.0), rtol=0, atol=1e-12)
    other = road_profile(road).elevation(xf)
    assert np.max(np.abs(other - lane.elevation(xf))) > 1e-3
