"""A line of constant moving forces (any number of axles): linearity, the
closed-form series, and the VBI limit of a vehicle that cannot vibrate."""
from dataclasses import replace

import numpy as np
import pytest

from test_crossing_closed_forms import moving_force_midspan
from test_planar_vehicle import articulated, three_axle_rigid
from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.monolithic import integrate_modal, simulate_moving_loads, simulate_vbi
from vbi_cosim.core.params import Axle, Body, Bridge, PlanarVehicle, Road, Run, Scenario


def undamped_beam() -> Bridge:
    return Bridge(50.0, 6.96e10, 6818.5, damping_ratio=0.0, elements=20, modes=10)


@pytest.mark.parametrize("make", [three_axle_rigid, lambda: articulated(3)])
def test_a_line_of_forces_is_the_sum_of_single_forces_and_the_series(make):
    speed = 22.0
    s = Scenario(undamped_beam(), make(), Road(approach=0.0),
                 Run(speed=speed, time_step=5e-4, vbi=False))
    c = crossing(s)
    r = simulate_moving_loads(c)
    loads, offsets = c.vehicle.static_loads, c.vehicle.axle_offset
    mid = c.basis.shapes(np.array([25.0]))[0]
    single = []
    for i, w in enumerate(loads):
        forces = np.zeros(c.positions.shape)
        forces[:, i] = w
        single.append(integrate_modal(c, forces)[0] @ mid)
    total = np.sum(single, axis=0)
    scale = np.max(np.abs(r.midspan_displacement))
    assert np.max(np.abs(total - r.midspan_displacement)) < 1e-10 * scale
    # closed form: each force enters at t_i = offset_i / v and is on the span while
    # the front one is (t <= L / v)
    on = r.t <= 50.0 / speed
    t = r.t[on]
    exact = sum(np.where(t >= o / speed, moving_force_midspan(t - o / speed, w,
                                                                s.bridge, speed), 0.0)
                for w, o in zip(loads, offsets))
    err = np.max(np.abs(r.midspan_displacement[on] - exact)) / np.max(np.abs(exact))
    assert err < 2e-3, err
    assert len(loads) >= 3


def soft(vehicle: PlanarVehicle) -> PlanarVehicle:
    """Suspensions of 1 N/m without dampers and 1 kg axles: each body then rests
    on its axles with a nearly constant force."""
    def axle(a: Axle) -> Axle:
        return replace(a, mass=1.0, suspension_stiffness=1.0, suspension_damping=0.0,
                       tyre_damping=0.0)
    bodies = tuple(Body(b.mass, b.pitch_inertia, tuple(axle(a) for a in b.axles))
                   for b in vehicle.bodies)
    return replace(vehicle, bodies=bodies)


@pytest.mark.parametrize("make", [three_axle_rigid, lambda: articulated(3)])
def test_vbi_tends_to_the_moving_forces_as_the_vehicle_softens(make):
    s = Scenario(undamped_beam(), soft(make()), Road(approach=0.0),
                 Run(speed=22.0, time_step=1e-3))
    c = crossing(s)
    vbi = simulate_vbi(c)
    ml = simulate_moving_loads(c)
    scale = np.max(np.abs(ml.midspan_displacement))
    assert np.max(np.abs(vbi.midspan_displacement - ml.midspan_displacement)) \
        < 1e-4 * scale
    for w, name in zip(c.vehicle.static_loads, c.vehicle.wheel_names):
        assert np.max(np.abs(vbi[f"{name}_force"] - w)) < 1e-3 * w
    # the real vehicle interacts: its response differs by far more
    real = simulate_vbi(crossing(replace(s, vehicle=make())))
    assert np.max(np.abs(real.midspan_displacement - ml.midspan_displacement)) \
        > 1e-2 * scale


def test_batched_monte_carlo_equals_the_monolithic_solver_for_five_axles():
    """The batched path (shared step operators, many roughness realisations) and
    the per-crossing solver, for the 5-axle truck with tyre damping."""
    from vbi_cosim.montecarlo import simulate_maxima
    from vbi_cosim.core.presets import eu_5_axle, teesta
    from vbi_cosim.core.road import random_profiles
    s = replace(teesta(), vehicle=eu_5_axle(), road=Road(road_class="A-B", seed=1,
                                                         approach=20.0))
    profiles = random_profiles(s.road, [1, 2, 3])
    m = simulate_maxima(s, profiles, seeds=[1, 2, 3])
    for k, p in enumerate(profiles):
        r = simulate_vbi(crossing(s, profile=p))
        assert m.midspan[k] == pytest.approx(-np.min(r.midspan_displacement), rel=1e-10)
        for w in r.info["wheel_names"]:
            assert m.force[w][k] == pytest.approx(np.max(r[f"{w}_force"]), rel=1e-10)
