"""The per-step fast paths of the FMU holders against the ``vbi_cosim`` core they
tabulate: the Newmark step map, the contact forces and the mode shapes at the
axles."""
from __future__ import annotations


import numpy as np

from vbi_cosim.fmus.steppers import BridgeStepper, VehicleStepper
from vbi_cosim.core.modal import modal_basis
from vbi_cosim.core.newmark import NewmarkCoefficients
from vbi_cosim.core.presets import teesta
from vbi_cosim.core.subsystems import BridgeSubsystem, VehicleSubsystem
from vbi_cosim.core.vehicle import vehicle_model

DT = 1e-3


def test_bridge_stepper_is_the_core_step_to_round_off():
    sc = teesta()
    basis = modal_basis(sc.bridge)
    core = BridgeSubsystem(basis, NewmarkCoefficients(DT))
    fast = BridgeStepper(basis, DT, 0.25, 0.5)
    rng = np.random.default_rng(1)
    x = np.array([3.0, -1.0])
    forces = np.array([1.2e5, 9e4])
    state = core.initial_state(x, forces)
    fast.start(x, forces)
    for _ in range(400):
        x = x + rng.uniform(0.0, 0.5, 2)
        f = forces * (1 + 0.1 * rng.standard_normal(2))
        state = core.step(state, x, f)
        fast.step(x, f)
    scale = np.abs(state.u).max()
    assert np.abs(fast.state.u - state.u).max() < 1e-11 * scale
    points = (float(x[0]), float(x[1]))
    np.testing.assert_allclose(fast.deflections(points), core.deflection(state, x),
                               rtol=1e-11, atol=1e-11 * scale)
    np.testing.assert_allclose(fast.shapes(points), basis.shapes(x), rtol=1e-13, atol=1e-15)


def test_vehicle_stepper_is_the_core_step_to_round_off():
    sc = teesta()
    model = vehicle_model(sc.vehicle)
    core = VehicleSubsystem(model, NewmarkCoefficients(DT))
    fast = VehicleStepper(model, DT, 0.25, 0.5)
    rng = np.random.default_rng(2)
    y = np.zeros(2)
    state = core.initial_state(y)
    for _ in range(400):
        y = 1e-3 * rng.standard_normal(2)
        state = core.step(state, y)
        fast.step(y)
    np.testing.assert_allclose(fast.state.u, state.u, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(fast.contact_forces(y), core.contact_forces(state, y), rtol=1e-12)


def test_a_step_size_change_keeps_the_state_and_is_remembered():
    basis = modal_basis(teesta().bridge)
    fast = BridgeStepper(basis, DT, 0.25, 0.5)
    fast.step((3.0, 5.0), np.array([1e5, 1e5]))
    before = fast.x.copy()
    fast.set_dt(DT / 2)
    assert np.array_equal(fast.x, before) and fast.dt == DT / 2
    maps = dict(fast._maps)
    fast.set_dt(DT)
    fast.set_dt(DT / 2)
    assert fast._maps.keys() == maps.keys()            # no new tabulation

