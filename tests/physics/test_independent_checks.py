"""Checks against independent truth that every copy of a kernel must pass: damping
of the modes (logarithmic decrement, damped single-DOF closed form), the impact
factor's reference, and the contact force's damping term (finite differences of
the displacement histories). Expected values come from closed forms, not from the
solver."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from vbi_cosim import metrics, montecarlo
from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.modal import modal_basis
from vbi_cosim.core.monolithic import simulate_moving_loads, simulate_vbi, static_crossing
from vbi_cosim.core.newmark import NewmarkCoefficients, State
from vbi_cosim.core.params import GRAVITY, Road, Run, Scenario, SprungMass
from vbi_cosim.core.presets import teesta, teesta_bridge
from vbi_cosim.core.road import random_profiles
from vbi_cosim.core.subsystems import BridgeSubsystem

ZETA = 0.05


def one_mode_crossing(vbi: bool, speed: float = 25.0, extra_time: float = 3.0,
                      elements: int = 40) -> Scenario:
    """A sprung mass over the Teesta span reduced to its first mode (5 % damping),
    then ``extra_time`` of free vibration of the deck."""
    return Scenario(bridge=replace(teesta_bridge(), modes=1, elements=elements,
                                   damping_ratio=ZETA),
                    vehicle=SprungMass(mass=20000.0, stiffness=1.0e6, damping=2.0e4),
                    road=Road(approach=5.0),
                    run=Run(speed=speed, time_step=1e-3, vbi=vbi, extra_time=extra_time))


def positive_peaks(w: np.ndarray) -> np.ndarray:
    """Values of the local maxima of a sampled history."""
    i = np.flatnonzero((w[1:-1] > w[:-2]) & (w[1:-1] >= w[2:])) + 1
    return w[i]


def test_free_decay_of_one_mode_has_the_logarithmic_decrement_of_its_damping():
    s = one_mode_crossing(vbi=True)
    r = simulate_vbi(crossing(s))
    off = r.front_position > s.bridge.span
    peaks = positive_peaks(r.midspan_displacement[off])[1:]      # whole cycles only
    assert peaks.size >= 5
    decrement = math.log(peaks[0] / peaks[-1]) / (peaks.size - 1)
    assert decrement == pytest.approx(2 * math.pi * ZETA / math.sqrt(1 - ZETA**2), rel=5e-4)


def test_the_partitioned_bridge_decays_with_the_logarithmic_decrement_of_its_damping():
    basis = modal_basis(replace(teesta_bridge(), modes=1, damping_ratio=ZETA))
    period = 2 * math.pi / basis.omega[0]
    bridge = BridgeSubsystem(basis, NewmarkCoefficients(period / 400))
    state = State(np.ones(1), np.zeros(1), -basis.omega**2)
    q = [1.0]
    for _ in range(400 * 6):
        state = bridge.step(state, np.array([-10.0]), np.zeros(1))   # no force
        q.append(float(state.u[0]))
    peaks = positive_peaks(np.array(q))
    decrement = math.log(peaks[0] / peaks[-1]) / (peaks.size - 1)
    assert peaks.size == 5
    assert decrement == pytest.approx(2 * math.pi * ZETA / math.sqrt(1 - ZETA**2), rel=5e-4)


def damped_moving_force_midspan(t, s: Scenario, force: float) -> np.ndarray:
    """Midspan deflection [m, up +] of the first mode of a simply supported beam
    under a point force [N, down +] crossing at speed v from x = 0 at t = t_in,
    from rest: q'' + 2 zeta w q' + w^2 q = -phi(vt) P, phi = sqrt(2 / (m L))
    sin(pi x / L), w = (pi / L)^2 sqrt(EI / m); the closed-form forced response while
    the force is on the span, free damped vibration after it has left."""
    b, v = s.bridge, s.run.speed
    amp = math.sqrt(2.0 / (b.mass_per_length * b.span))
    w = (math.pi / b.span) ** 2 * math.sqrt(b.flexural_rigidity / b.mass_per_length)
    wd = w * math.sqrt(1 - ZETA**2)
    sigma = ZETA * w
    big_w = math.pi * v / b.span
    f0 = -amp * force
    den = (w**2 - big_w**2) ** 2 + (2 * sigma * big_w) ** 2
    a_sin, a_cos = f0 * (w**2 - big_w**2) / den, -f0 * 2 * sigma * big_w / den

    def forced(tau):
        c1 = -a_cos                                      # q(0) = 0
        c2 = (sigma * c1 - a_sin * big_w) / wd           # q'(0) = 0
        q = (a_sin * np.sin(big_w * tau) + a_cos * np.cos(big_w * tau)
             + np.exp(-sigma * tau) * (c1 * np.cos(wd * tau) + c2 * np.sin(wd * tau)))
        dq = (a_sin * big_w * np.cos(big_w * tau) - a_cos * big_w * np.sin(big_w * tau)
              + np.exp(-sigma * tau) * ((c2 * wd - sigma * c1) * np.cos(wd * tau)
                                        - (c1 * wd + sigma * c2) * np.sin(wd * tau)))
        return q, dq

    t_in = s.road.approach / v
    t_out = t_in + b.span / v
    tau = np.asarray(t) - t_in
    q_out, dq_out = forced(t_out - t_in)
    q = np.where(tau < 0.0, 0.0, forced(np.clip(tau, 0.0, None))[0])
    after = np.asarray(t) - t_out
    free = np.exp(-sigma * after) * (q_out * np.cos(wd * after)
                                     + (dq_out + sigma * q_out) / wd * np.sin(wd * after))
    return amp * np.where(after > 0.0, free, q)


def test_damped_single_mode_under_a_moving_force_matches_the_closed_form():
    s = one_mode_crossing(vbi=False, speed=40.0)
    r = simulate_moving_loads(crossing(s))
    expected = damped_moving_force_midspan(r.t, s, s.vehicle.mass * GRAVITY)
    peak = np.abs(expected).max()
    assert np.abs(r.midspan_displacement - expected).max() < 5e-4 * peak


def test_impact_factor_of_the_static_crossing_against_itself_is_zero():
    static = static_crossing(crossing(teesta()))
    im = metrics.impact_factors(static, static)
    assert set(im) == {"midspan", "front", "rear"}
    assert all(v == 0.0 for v in im.values())
    dm = metrics.deflection_maxima(static)
    own = montecarlo.Maxima(wheel_names=("front", "rear"), midspan=np.array([dm["midspan"]]),
                            deflection={w: np.array([dm[w]]) for w in ("front", "rear")},
                            force={w: np.array([1.0]) for w in ("front", "rear")},
                            lift_off=np.zeros(1, bool), static_axle_loads=np.ones(2))
    assert all(v[0] == 0.0 for v in own.impact_factors(static).values())


def test_a_very_slow_crossing_has_an_impact_factor_near_zero_under_each_wheel():
    """At 1 m/s on a smooth deck the crossing is quasi-static: every IM, the
    deflection under each wheel as well as at midspan, is within 0.05 % of 0 (each
    against the static maximum of the same response)."""
    s = replace(teesta(), bridge=replace(teesta().bridge, modes=3),
                road=Road(approach=1.0), run=Run(speed=1.0, time_step=0.01))
    c = crossing(s)
    static = static_crossing(c)
    im = metrics.impact_factors(simulate_vbi(c), static)
    maxima = montecarlo.simulate_maxima(s, random_profiles(s.road, [0]), basis=c.basis)
    batched = {k: float(v[0]) for k, v in maxima.impact_factors(static).items()}
    for got in (im, batched):
        assert set(got) == {"midspan", "front", "rear"}
        for name, value in got.items():
            assert abs(value) < 5e-4, (name, value)


def tyre_damped_crossing() -> Scenario:
    """A sprung mass whose only spring and damper is the tyre (contact damping),
    fast over a smooth Teesta deck with 3 modes."""
    return Scenario(bridge=replace(teesta_bridge(), modes=3),
                    vehicle=SprungMass(mass=20000.0, stiffness=1.0e6, damping=2.0e5),
                    road=Road(approach=2.0), run=Run(speed=30.0, time_step=2.5e-4))


def central(f: np.ndarray, dt: float) -> np.ndarray:
    return (f[2:] - f[:-2]) / (2 * dt)


def second(f: np.ndarray, dt: float) -> np.ndarray:
    return (f[2:] - 2 * f[1:-1] + f[:-2]) / dt**2


@pytest.mark.parametrize("solver", ["monolithic", "batched"])
def test_contact_force_with_tyre_damping_is_k_gap_plus_c_gap_rate(solver):
    """F - W = k (y_c - u) + c d/dt (y_c - u), the rate by central differences of the
    histories; the vehicle's m u'' = F - W and the modes' q'' + 2 zeta w q' + w^2 q =
    -phi(x) F hold with the same differences (the contact point moves, so y_c' holds
    c v phi' q: the terms whose loss these residuals show)."""
    s = tyre_damped_crossing()
    veh = s.vehicle
    dt = s.run.time_step
    c = crossing(s)
    if solver == "monolithic":
        r = simulate_vbi(c)
    else:
        r = montecarlo.simulate_series(s, random_profiles(s.road, [0]), basis=c.basis)[0]
    force = r.front_force - veh.mass * GRAVITY
    x = r.front_position[1:-1]
    edge = 2 * s.run.speed * dt             # the deck's slope under the wheel jumps at the ends
    on = (x > edge) & (x < s.bridge.span - edge)
    scale = np.abs(force[1:-1][on]).max()
    if solver == "monolithic":
        u = r.y_v
        gap = r.front_displacement + r.front_road - u
        expected = veh.stiffness * gap[1:-1] + veh.damping * central(gap, dt)
        assert np.abs(force[1:-1] - expected)[on].max() < 1e-4 * scale
        assert np.abs(veh.mass * second(u, dt) - force[1:-1])[on].max() < 1e-4 * scale
        basis = modal_basis(s.bridge)
        q = r.q
        phi = basis.shapes(r.front_position)
        residual = (second(q, dt) + 2 * ZETA * basis.omega * central(q, dt)
                    + basis.omega**2 * q[1:-1] + phi[1:-1] * r.front_force[1:-1, None])
        load = np.abs(phi[1:-1] * r.front_force[1:-1, None]).max(axis=0)
        assert np.all(np.abs(residual[on]).max(axis=0) < 1e-4 * load)
    else:                      # the series carry no vehicle DOFs: the deck's equation
        mono = simulate_vbi(c)
        u = mono.y_v
        gap = r.front_displacement + r.front_road - u
        expected = veh.stiffness * gap[1:-1] + veh.damping * central(gap, dt)
        assert np.abs(force[1:-1] - expected)[on].max() < 1e-4 * scale
