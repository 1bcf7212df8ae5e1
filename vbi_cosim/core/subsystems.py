"""The two halves of the coupled system, each stepped on its own (partitioned).

They are the exact partition of the monolithic Newmark scheme: with the same
coefficients, and interface values at t + h that agree (iterated to convergence),
a vehicle step plus a bridge step reproduce one step of ``monolithic.integrate_vbi``.

- ``VehicleSubsystem``: M u'' + C u' + K u = S (k_c y_c + c_c y_c') with the contact
  displacement y_c = deck deflection + road elevation under each wheel (up positive)
  as input; output the contact forces F = W + k_c (y_c - u_c) + c_c (y_c' - u_c'),
  positive pushing the deck down.
- ``BridgeSubsystem``: q'' + 2 zeta omega q' + omega^2 q = -sum_i phi(x_i) F_i with the
  wheel positions x_i and forces F_i as input; output the deck deflection w(x) =
  phi(x) q (up positive) anywhere.

Both are stateless: ``initial_state`` gives the state at t0, then each ``step``
maps a state and the inputs at t + h to the state at t + h (h the step of the
coefficients); SI units throughout.
"""
from __future__ import annotations

import numpy as np

from .modal import ModalBasis
from .newmark import LinearNewmark, NewmarkCoefficients, State
from .vehicle import VehicleModel

__all__ = ["BridgeSubsystem", "VehicleContacts", "VehicleSubsystem"]


class VehicleSubsystem:
    """The vehicle on its contact springs, driven by the contact displacements."""

    def __init__(self, model: VehicleModel, coefficients: NewmarkCoefficients):
        self.model = model
        self.coefficients = coefficients
        self._selection = model.selection()
        self._integrator = LinearNewmark(model.mass, model.damping, model.stiffness,
                                         coefficients)

    @property
    def integrator(self) -> LinearNewmark:
        """The Newmark integrator of this half (linear in state and load, so a
        caller may tabulate ``integrator.step`` as a matrix)."""
        return self._integrator

    def load(self, y_contact, v_contact=None) -> np.ndarray:
        """Right-hand side S (k_c y_c + c_c y_c') [N, N m]."""
        v_contact = np.zeros(self.model.n_wheels) if v_contact is None else v_contact
        return self._selection @ (self.model.contact_stiffness * np.asarray(y_contact)
                                  + self.model.contact_damping * np.asarray(v_contact))

    def initial_state(self, y_contact, v_contact=None) -> State:
        """At rest in static equilibrium on the t0 contact displacements:
        K u0 = S (k_c y_c + c_c y_c'), u0' = 0 (as the monolithic solver starts)."""
        return self._integrator.static_state(self.load(y_contact, v_contact))

    def step(self, state: State, y_contact_next, v_contact_next=None) -> State:
        return self._integrator.step(state, self.load(y_contact_next, v_contact_next))

    def contact_forces(self, state: State, y_contact, v_contact=None) -> np.ndarray:
        v_contact = np.zeros(self.model.n_wheels) if v_contact is None else v_contact
        return self.model.contact_forces(state.u, state.v, y_contact, v_contact)


class BridgeSubsystem:
    """The modal bridge driven by point forces at moving positions."""

    def __init__(self, basis: ModalBasis, coefficients: NewmarkCoefficients):
        self.basis = basis
        self.coefficients = coefficients
        w = basis.omega
        self._integrator = LinearNewmark(np.eye(w.size),
                                         np.diag(2.0 * basis.damping_ratio * w),
                                         np.diag(w**2), coefficients)

    @property
    def integrator(self) -> LinearNewmark:
        """The Newmark integrator of this half (linear in state and load, so a
        caller may tabulate ``integrator.step`` as a matrix)."""
        return self._integrator

    def load(self, positions, forces) -> np.ndarray:
        """Modal forces -sum_i phi(x_i) F_i [N / sqrt(kg)]."""
        return -(self.basis.shapes(np.asarray(positions, dtype=float))
                 * np.asarray(forces, dtype=float)[:, None]).sum(axis=0)

    def initial_state(self, positions, forces) -> State:
        """At rest in static equilibrium under the t0 forces (q = 0 while no wheel
        is on the span, as the monolithic solver starts)."""
        return self._integrator.static_state(self.load(positions, forces))

    def step(self, state: State, positions_next, forces_next) -> State:
        return self._integrator.step(state, self.load(positions_next, forces_next))

    def deflection(self, state: State, x) -> np.ndarray:
        """Deck displacement w(x) [m, up positive], zero off the span."""
        return self.basis.shapes(np.asarray(x, dtype=float)) @ state.u


class VehicleContacts:
    """The vehicle alone on unilateral tyres over one interval of given contact
    displacements, in the form ``unilateral.located_step`` steps.

    The contact displacement y_c and its rate y_c' under each wheel (up +) vary
    linearly in time between the ends of the interval set by :meth:`interval`
    (what a partitioned vehicle knows of the deck and road within a step). A
    wheel on the road has its tyre spring and dashpot; an airborne one has none
    and its axle carries its unbalanced weight, -W on its hop DOF (DOFs from
    static equilibrium), as ``coupled.coupled_system`` with ``active``. States
    are (u, v, a) tuples; inputs are (y_c, y_c') pairs of (n_wheels,) arrays.
    """

    def __init__(self, model: VehicleModel, beta: float, gamma: float):
        self.model = model
        self.beta, self.gamma = beta, gamma
        self._ends = None
        self._factors = {}

    def interval(self, t0: float, inputs0, t1: float, inputs1) -> None:
        """The interval [t0, t1] [s] and the (y_c, y_c') at its ends."""
        self._ends = (t0, inputs0, t1, inputs1)

    def inputs(self, t: float):
        """(y_c, y_c') at time t, linear between the interval's ends."""
        t0, (y0, yd0), t1, (y1, yd1) = self._ends
        s = (t - t0) / (t1 - t0)
        return y0 + s * (y1 - y0), yd0 + s * (yd1 - yd0)

    def matrices(self, active):
        """(C, K): the vehicle's with the airborne wheels' tyres removed."""
        m = self.model
        active = np.asarray(active, dtype=bool)
        off = m.contact_dof[~active]
        damping, stiffness = m.damping.copy(), m.stiffness.copy()
        damping[off, off] -= m.contact_damping[~active]
        stiffness[off, off] -= m.contact_stiffness[~active]
        return damping, stiffness

    def load(self, inputs, active) -> np.ndarray:
        """S (k_c y_c + c_c y_c') over the wheels on the road, -W on the hops of
        the airborne ones [N, N m]."""
        m = self.model
        y, yd = inputs
        f = np.zeros(m.n_dof)
        f[m.contact_dof] = np.where(active, m.contact_stiffness * y + m.contact_damping * yd,
                                    -m.static_loads)
        return f

    def step(self, state, h: float, inputs, active):
        """Newmark step of length h [s] to the time of ``inputs``."""
        key = (h, tuple(bool(a) for a in active))
        integrator = self._factors.get(key)
        if integrator is None:
            if len(self._factors) > 64:          # substeps of located switches: bounded
                self._factors.clear()
            damping, stiffness = self.matrices(np.asarray(active, dtype=bool))
            integrator = self._factors[key] = LinearNewmark(
                self.model.mass, damping, stiffness,
                NewmarkCoefficients(h, self.beta, self.gamma))
        s = integrator.step(State(*state), self.load(inputs, active))
        return s.u, s.v, s.a

    def balanced(self, state, inputs, active):
        """The state with its acceleration from the equation of motion."""
        u, v, _ = state
        damping, stiffness = self.matrices(np.asarray(active, dtype=bool))
        return u, v, np.linalg.solve(self.model.mass, self.load(inputs, active)
                                     - damping @ v - stiffness @ u)

    def spring_and_force(self, state, inputs):
        """(S, F) per wheel [N]: the tyre's spring part W + k_c (y_c - u_c) and the
        force S + c_c (y_c' - u_c') it would exert on the road (+ pushing down)."""
        m = self.model
        u, v, _ = state
        y, yd = inputs
        spring = m.static_loads + m.contact_stiffness * (y - u[m.contact_dof])
        return spring, spring + m.contact_damping * (yd - v[m.contact_dof])

    def indicators(self, state, inputs, active):
        """Per wheel: F on the road, min(S, F) in the air [N] (contact wanted > 0)."""
        spring, force = self.spring_and_force(state, inputs)
        return np.where(active, force, np.minimum(spring, force))
