"""Crossings against closed forms and a published verification case."""
import math
from dataclasses import replace

import numpy as np
import pytest

from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.monolithic import simulate_moving_loads, simulate_vbi, static_crossing
from vbi_cosim.core.params import GRAVITY, Bridge, Road, Run, Scenario, SprungMass
from vbi_cosim.core.presets import teesta


def moving_force_midspan(t, p, b: Bridge, v, terms=199):
    """Undamped simply supported beam under a constant force P moving at v (notes
    section 7): midspan deflection, up positive, while the force is on the span."""
    w0 = 2 * p * b.span**3 / (math.pi**4 * b.flexural_rigidity)
    omega = math.pi * v / b.span
    f1 = b.first_frequency_hz
    alpha = v / (2 * f1 * b.span)
    w = np.zeros_like(t)
    for j in range(1, terms + 1, 2):
        omega_j = j**2 * 2 * math.pi * f1
        w += math.sin(j * math.pi / 2) / (j**2 * (j**2 - alpha**2)) \
            * (np.sin(j * omega * t) - alpha / j * np.sin(omega_j * t))
    return -w0 * w


@pytest.mark.parametrize("speed", [10.0, 30.0, 80.0])
def test_moving_constant_force_matches_closed_form(speed):
    b = Bridge(50.0, 6.96e10, 6818.5, damping_ratio=0.0, elements=20, modes=10)
    s = Scenario(b, SprungMass(mass=20000.0, stiffness=1e6), Road(approach=0.0),
                 Run(speed=speed, time_step=5e-4, vbi=False))
    r = simulate_moving_loads(crossing(s))
    on = r.t <= b.span / speed
    exact = moving_force_midspan(r.t[on], 20000.0 * GRAVITY, b, speed)
    err = np.max(np.abs(r.midspan_displacement[on] - exact)) / np.max(np.abs(exact))
    assert err < 2e-3, err


def sprung_mass_case(dt=1e-3):
    """The notes' verification case: L = 25 m, EI = 3.5e10 * 1.3901, m = 18358 kg/m,
    5750 kg on 1.595e6 N/m at 25 m/s, undamped, 100 modes."""
    b = Bridge(span=25.0, flexural_rigidity=3.5e10 * 1.3901, mass_per_length=18358.0,
               damping_ratio=0.0, elements=100, modes=100)
    v = SprungMass(mass=5750.0, stiffness=1.595e6, damping=0.0)
    return Scenario(b, v, Road(approach=0.0), Run(speed=25.0, time_step=dt))


def test_sprung_mass_verification_case():
    r = simulate_vbi(crossing(sprung_mass_case()))
    i = int(np.argmin(r.midspan_displacement))
    assert -r.midspan_displacement[i] == pytest.approx(0.4185e-3, rel=5e-3)
    assert r.t[i] == pytest.approx(0.436, abs=0.01)


def test_vbi_with_a_rigid_vehicle_spring_tends_to_the_moving_load():
    """A very stiff sprung mass with no damping behaves like a moving mass; a very
    soft one like a moving constant force: with k -> 0 the VBI run equals no VBI."""
    s = sprung_mass_case(dt=2e-3)
    s = replace(s, bridge=replace(s.bridge, modes=10, elements=20),
                vehicle=SprungMass(mass=5750.0, stiffness=1.0))
    c = crossing(s)
    vbi = simulate_vbi(c).midspan_displacement
    ml = simulate_moving_loads(c).midspan_displacement
    assert np.max(np.abs(vbi - ml)) < 1e-5 * np.max(np.abs(ml))


def test_slow_crossing_tends_to_the_static_crossing():
    s = teesta()
    s = replace(s, run=replace(s.run, speed=0.5, time_step=0.05))
    c = crossing(s)
    dyn = simulate_vbi(c).midspan_displacement
    sta = static_crossing(c).midspan_displacement
    assert np.max(np.abs(dyn - sta)) < 0.01 * np.max(np.abs(sta))


def test_teesta_static_maximum_with_full_and_body_only_loads():
    """Full axle loads: the envelope maximum of two point loads 5.3 m apart near
    P L^3/48EI of the total; body-only loads is the paper's ~6.1 mm case."""
    s = teesta()
    st = static_crossing(crossing(s))
    w_total = (17000 + 1600) * GRAVITY * 50.0**3 / (48 * 6.96e10)
    assert 0.97 * w_total < -st.midspan_displacement.min() < w_total
    two = replace(s, bridge=replace(s.bridge, modes=2),
                  run=replace(s.run, static_loads="sprung-only"))
    assert -static_crossing(crossing(two)).midspan_displacement.min() \
        == pytest.approx(6.1e-3, abs=0.05e-3)


def test_newmark_is_second_order_in_dt():
    """Smooth-deck Teesta crossing: midspan deflection at common times, steps
    h, h/2, h/4 against h/32: observed order 2."""
    s = teesta()
    s = replace(s, road=replace(s.road, approach=0.0))
    runs = {}
    for dt in (8e-3, 4e-3, 2e-3, 2.5e-4):
        r = simulate_vbi(crossing(replace(s, run=replace(s.run, time_step=dt))))
        runs[dt] = r
    ref = runs[2.5e-4]
    t_common = runs[8e-3].t[runs[8e-3].t <= ref.t[-1] - 1e-9][::1]
    stride = {dt: int(round(8e-3 / dt)) for dt in runs}
    errors = []
    for dt in (8e-3, 4e-3, 2e-3):
        n = t_common.size
        a = runs[dt].midspan_displacement[::stride[dt]][:n]
        b = ref.midspan_displacement[::stride[2.5e-4]][:n]
        errors.append(np.max(np.abs(a - b)))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((rates > 1.8) & (rates < 2.3)), rates
