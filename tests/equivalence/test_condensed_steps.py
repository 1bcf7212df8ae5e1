"""The condensed Newmark step (``coupled.CondensedSystem``) against the dense
coupled system it condenses: one solve, one step and the equilibrium
acceleration against ``coupled.coupled_system`` solved by LAPACK, with tyre
damping and a wheel in the air; and a whole many-mode crossing against the
straightforward loop ``integrate_vbi_reference``."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from scenario_helpers import short
from vbi_cosim.core import coupled
from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.monolithic import integrate_vbi, integrate_vbi_reference
from vbi_cosim.core.newmark import NewmarkCoefficients
from vbi_cosim.core.presets import teesta, vehicle_preset
from vbi_cosim.core.unilateral import simulate_vbi_unilateral


def rough_crossing(vehicle: str, modes: int, road_class: str = "C-D"):
    s = short(teesta(), road_class=road_class, modes=modes, seed=3)
    return crossing(dataclasses.replace(s, vehicle=vehicle_preset(vehicle)))


@pytest.mark.parametrize("vehicle", ["h20-44", "eu-5-axle"])
@pytest.mark.parametrize("airborne", [None, 1])
def test_one_step_is_the_dense_solve(vehicle, airborne):
    """eu-5-axle has tyre damping (the deck-rate term v phi' and the damping
    coupling); ``airborne``: that wheel has no tyre and carries -W."""
    c = rough_crossing(vehicle, modes=12)
    mass, damping0, stiffness0 = coupled.coupled_constant_matrices(c)
    system = coupled.CondensedSystem(c)
    co = NewmarkCoefficients(0.37e-3, 0.25, 0.5)                 # a substep
    j = int(np.argmax(np.all(c.shapes.any(axis=2), axis=1))) + 40  # every wheel on the deck
    active = None
    if airborne is not None:
        active = np.ones(c.vehicle.n_wheels, dtype=bool)
        active[airborne] = False
    phi, dphi, r, rd = c.shapes[j], c.slopes[j], c.road[j], c.road_rate[j]
    g = c.vehicle.contact_stiffness * r + c.vehicle.contact_damping * rd
    rng = np.random.default_rng(5)
    n = mass.shape[0]
    state = np.array([1e-3 * rng.standard_normal(n), 1e-2 * rng.standard_normal(n),
                      rng.standard_normal(n)])
    damping, stiffness, load = coupled.coupled_system(c, phi, dphi, r, rd, damping0,
                                                      stiffness0, active=active)
    keff = co.effective_matrix(mass, damping, stiffness)
    u = np.linalg.solve(keff, load + co.history(mass, damping, *state))
    v, a = co.update(u, *state)
    factors = system.factors(co, phi, dphi, active)
    got = system.step(co, factors, state, g, active)
    assert np.max(np.abs(got[0] - u)) <= 1e-13 * np.max(np.abs(u))
    # the rates divide by h: compare them on the scale of the terms they cancel
    assert np.max(np.abs(got[2] - a)) <= 1e-13 * co.a0 * np.max(np.abs(state[0]))
    assert np.max(np.abs(got[1] - v)) <= 1e-13 * co.a1 * np.max(np.abs(state[0]))
    rhs = rng.standard_normal(n)
    x = system.solve(factors, rhs.copy(), np.empty(n))
    assert np.max(np.abs(keff @ x - rhs)) <= 1e-12 * np.max(np.abs(rhs))
    acc = np.linalg.solve(mass, load - damping @ state[1] - stiffness @ state[0])
    got = system.acceleration(phi, dphi, g, active, state[0], state[1])
    assert np.max(np.abs(got - acc)) <= 1e-13 * np.max(np.abs(acc))


@pytest.mark.parametrize("vehicle", ["h20-44", "eu-5-axle"])
def test_many_modes_crossing_is_the_reference_loop(vehicle):
    """40 modes: above ``CONDENSED_FROM``, so ``integrate_vbi`` marches condensed
    solves; the reference loop assembles and solves the dense system each step
    (measured: 5e-12 and 1e-10 of the largest value)."""
    c = rough_crossing(vehicle, modes=40)
    assert coupled.condensed_march_pays(c)
    got, ref = integrate_vbi(c), integrate_vbi_reference(c)
    for a, b in zip(got, ref):
        assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(b))


def test_many_modes_unilateral_without_lift_off_is_the_linear_run():
    """Class A-B, 40 modes: no wheel lifts off, so the unilateral run is the
    linear one (its steps factored anew only where it checks)."""
    c = rough_crossing("eu-5-axle", modes=40, road_class="A-B")
    uni = simulate_vbi_unilateral(c)
    ref = integrate_vbi_reference(c)
    assert uni.info["lift_offs"] == 0
    nv = c.vehicle.n_dof
    q = uni["q"]
    assert np.max(np.abs(q - ref[0][:, nv:])) <= 1e-9 * np.max(np.abs(ref[0][:, nv:]))
