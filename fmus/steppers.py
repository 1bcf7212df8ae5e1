"""Stateful holders of the ``vbi_cosim.core.subsystems`` steppers, for the FMUs.

``vbi_cosim.core.subsystems`` is stateless (``step(state, ...) -> state``) and
factorised for one step size; an FMU needs its current state and may be driven
with another communication step. These holders keep (subsystem, state), switch
the subsystem when the step changes (the state is kept), and hold no physics:
the equations, the initial accelerations and the contact forces are the core's.
Both start at rest in static equilibrium with the accelerations of the t0 inputs.

Speed: a Newmark step of a linear system is a linear map of (state,
load). The holders tabulate that map once per step size by applying the core's
own ``step`` to unit vectors (:func:`step_map`), then advance the flat state
``x = [u, v, a]`` with two small matrix products; the vehicle's contact forces,
affine in (state, contact displacement), are tabulated the same way and
stacked under its step map, so a step gives the forces of its end as well. Same
scheme, same numbers to round-off (the result differs from a per-step LU solve
in the last bits only). Mode shapes at the contact points are evaluated once
per tuple of positions (:class:`ShapeCache`, the basis's own interpolation) and
serve both the modal load and the deflection outputs.
"""
from __future__ import annotations

import numpy as np

from .physics import (BridgeSubsystem, ModalBasis, NewmarkCoefficients, State,
                      VehicleContacts, VehicleModel, VehicleSubsystem)
from .physics import unilateral as unilateral_module

_MAPS_KEPT = 8
"""Step sizes whose tabulated maps are kept (the master's h differs between
steps in the last bits: t_{n+1} - t_n with t_n = t0 + n h)."""


def _pack(state: State) -> np.ndarray:
    return np.concatenate([state.u, state.v, state.a])


def _unpack(x: np.ndarray, n: int) -> State:
    return State(x[:n], x[n:2 * n], x[2 * n:])


def step_map(step, n_dof: int, n_input: int):
    """(A, B) with ``step(State, w) == A x + B w`` for the flat state x, by
    applying the linear ``step(state, w) -> State`` to unit vectors."""
    eye = np.eye(3 * n_dof + n_input)
    cols = [_pack(step(_unpack(e[:3 * n_dof], n_dof), e[3 * n_dof:])) for e in eye]
    m = np.column_stack(cols)
    return np.ascontiguousarray(m[:, :3 * n_dof]), np.ascontiguousarray(m[:, 3 * n_dof:])


class _Holder:
    _kind = None

    def __init__(self, model, dt: float, beta: float, gamma: float, n_dof: int, n_input: int):
        self.model = model
        self.beta, self.gamma = beta, gamma
        self.n_dof, self.n_input = n_dof, n_input
        self._maps: dict[float, tuple] = {}
        self.x = np.zeros(3 * n_dof)
        self._use(dt)

    def _use(self, dt: float) -> None:
        entry = self._maps.get(dt)
        if entry is None:
            system = self._kind(self.model, NewmarkCoefficients(dt, self.beta, self.gamma))
            entry = (system, *step_map(self._linear_step(system), self.n_dof, self.n_input))
            if len(self._maps) >= _MAPS_KEPT:
                self._maps.pop(next(iter(self._maps)))
            self._maps[dt] = entry
        self.system, self._A, self._B = entry
        self._dt = dt

    @property
    def dt(self) -> float:
        return self._dt

    def set_dt(self, dt: float) -> None:
        """Use a step of dt [s] from now on (keeps the state)."""
        if dt != self._dt:
            self._use(dt)

    @property
    def state(self) -> State:
        """The current (u, v, a), views of the flat state."""
        return _unpack(self.x, self.n_dof)

    def save(self) -> tuple:
        """What evolves: (dt, copy of the flat state)."""
        return self._dt, self.x.copy()

    def restore(self, saved: tuple) -> None:
        dt, x = saved
        self.set_dt(dt)
        self.x = x.copy()

    def _advance(self, w) -> None:
        self.x = self._A @ self.x + self._B @ w


def _key(y_contact, v_contact) -> tuple:
    """The exact values of the vehicle's inputs, to compare them cheaply."""
    return (np.asarray(y_contact, dtype=float).tobytes(),
            None if v_contact is None else np.asarray(v_contact, dtype=float).tobytes())


class VehicleStepper(_Holder):
    """A ``VehicleSubsystem`` and its state; inputs: contact displacement y_c [m]
    and its rate y_c' [m/s] under each wheel (up +).

    ``unilateral`` True: a tyre pushes and never pulls. A step in which a
    wheel's contact indicator changes sign (the force on the road, min(spring
    part, force) in the air) is split at the located switching time on the
    inputs interpolated linearly across the step (``unilateral.located_step``
    on ``VehicleContacts``); an airborne wheel's force is 0. Steps without a
    switch while every wheel is on the road are the linear ones."""

    _kind = VehicleSubsystem

    def __init__(self, model: VehicleModel, dt: float, beta: float, gamma: float,
                 unilateral: bool = False):
        super().__init__(model, dt, beta, gamma, model.n_dof, 2 * model.n_wheels)
        n, w = model.n_dof, model.n_wheels
        # contact forces F = F0 + Fx x + Fy [y_c, y_c'], tabulated from the core's
        forces = lambda x, y: self.system.contact_forces(  # noqa: E731
            _unpack(x, n), y[:w], y[w:])
        self._F0 = np.asarray(forces(np.zeros(3 * n), np.zeros(2 * w)), dtype=float)
        self._Fx = np.column_stack([forces(e, np.zeros(2 * w)) - self._F0
                                    for e in np.eye(3 * n)])
        self._Fy = np.column_stack([forces(np.zeros(3 * n), e) - self._F0
                                    for e in np.eye(2 * w)])
        self.unilateral = bool(unilateral)
        self._contacts = VehicleContacts(model, beta, gamma)
        self._tolerance = unilateral_module.EVENT_TOLERANCE * model.static_loads
        self._pull = -self._tolerance
        self._stacks: dict[float, tuple] = {}
        self._stack()
        self.start(np.zeros(w))

    def _use(self, dt: float) -> None:
        super()._use(dt)
        if hasattr(self, "_stacks"):
            self._stack()

    def _stack(self) -> None:
        """The step map and the contact forces after it in one: [x'; F' - F0] =
        M x + N w with M = [A; Fx A], N = [B; Fx B + Fy] (per step size)."""
        entry = self._stacks.get(self._dt)
        if entry is None:
            if len(self._stacks) >= _MAPS_KEPT:
                self._stacks.pop(next(iter(self._stacks)))
            entry = self._stacks[self._dt] = (
                np.vstack([self._A, self._Fx @ self._A]),
                np.vstack([self._B, self._Fx @ self._B + self._Fy]))
        self._M, self._N = entry

    @staticmethod
    def _linear_step(system):
        n = system.model.n_wheels
        return lambda state, y: system.step(state, y[:n], y[n:])

    def _inputs(self, y_contact, v_contact):
        y = np.asarray(y_contact, dtype=float)
        yd = self._at_rest if v_contact is None else np.asarray(v_contact, dtype=float)
        return np.concatenate([y, yd])

    def start(self, y_contact, v_contact=None) -> None:
        """At rest in static equilibrium on the t0 inputs, every wheel on the road."""
        n = self.model.n_wheels
        self._at_rest = np.zeros(n)
        w = self._inputs(y_contact, v_contact)
        self.x = _pack(self.system.initial_state(w[:n], w[n:]))
        self.active = np.ones(n, dtype=bool)
        self._on_road = True
        self.lift_offs = 0
        self._w = w
        self._forces = None

    def step(self, y_contact, v_contact=None) -> None:
        """One step of dt to the inputs given (the values at its end).

        While every wheel is on the road one product gives the new state and
        its contact forces; they are kept for :meth:`contact_forces` at the
        same inputs (what the step's outputs ask), so the pull check of the
        unilateral tyre costs one comparison."""
        w = self._inputs(y_contact, v_contact)
        self._forces = None
        if self._on_road:
            z = self._M @ self.x + self._N @ w
            n3 = 3 * self.n_dof
            force = z[n3:]
            force += self._F0
            if not self.unilateral or not (force < self._pull).any():
                self.x = z[:n3]
                self._forces = (_key(y_contact, v_contact), force)
                self._w = w
                return
        self._located_step(w)
        self._w = w

    def _located_step(self, w) -> None:
        nw, dt = self.model.n_wheels, self._dt
        self._contacts.interval(0.0, (self._w[:nw], self._w[nw:]), dt, (w[:nw], w[nw:]))
        now = self.state
        state, active, events = unilateral_module.located_step(
            self._contacts, (now.u, now.v, now.a), 0.0, dt, (w[:nw], w[nw:]), self.active,
            self._tolerance, unilateral_module.MIN_SUBSTEP * dt)
        self.x = np.concatenate(state)
        self.active = np.asarray(active, dtype=bool)
        self._on_road = bool(self.active.all())
        self.lift_offs += sum(kind == "lift-off" for _, _, kind in events)

    def contact_forces(self, y_contact, v_contact=None) -> np.ndarray:
        """F [N], + pushing the deck down, for the current state and inputs; 0 for
        an airborne wheel."""
        kept = self._forces
        if kept is not None and kept[0] == _key(y_contact, v_contact):
            return kept[1]                     # the step's, same state and inputs
        force = self._F0 + self._Fx @ self.x + self._Fy @ self._inputs(y_contact, v_contact)
        return force if self._on_road else np.where(self.active, force, 0.0)

    def save(self) -> tuple:
        """What evolves: (dt, copies of the flat state, contact set and last
        inputs, lift-off count)."""
        return self._dt, self.x.copy(), self.active.copy(), self._w.copy(), self.lift_offs

    def restore(self, saved: tuple) -> None:
        dt, x, active, w, lift_offs = saved
        self.set_dt(dt)
        self.x, self.active, self._w = x.copy(), active.copy(), w.copy()
        self._on_road = bool(self.active.all())
        self.lift_offs = lift_offs
        self._forces = None


class ShapeCache:
    """``basis.shapes`` at a few points, remembered for the last points asked.

    Any ``ModalBasis`` (equal elements, the non-uniform nodes of a girder,
    imported modes): the basis's own Hermite interpolation of its nodal vectors
    (``beam.hermite_interpolate``, given the tuple of points: its scalar path for
    a few points), evaluated once per new tuple of points, which serves both the
    modal load and the deflection outputs of a step."""

    def __init__(self, basis: ModalBasis):
        self.basis = basis
        self._key = None
        self._value = None

    def __call__(self, points: tuple) -> np.ndarray:
        """(len(points), N) mode shapes at the points (floats) [1/sqrt(kg)]; zero
        off the deck."""
        if points != self._key:
            self._value = self.basis.shapes(points)     # a tuple: the scalar path
            self._key = points
        return self._value


class EffectTable:
    """``LoadEffects.response`` at one time, tabulated for the last contact positions.

    A load effect is linear in the modal coordinates q and the contact forces F
    for fixed positions x: E = C q + B(x) F, C = ``effects.modal``. With the
    mode-acceleration correction (``LoadEffects.response``), row i of B is the
    exact static effect of a unit force at x_i less what the truncated modes
    carry of it statically, B_i = G(x_i) + (phi(x_i) / omega^2) C^T; the plain
    modal sum has B = 0. B is tabulated once per new tuple of positions, through
    the scalar paths of the influence lines and mode shapes (the few points of a
    step); an iterated coupling, whose forces change at fixed positions, then
    costs two small products per evaluation. Same numbers as ``response`` to
    round-off."""

    def __init__(self, effects, corrected: bool):
        self.effects = effects
        self.corrected = corrected
        self._key = None
        self._b = None

    def __call__(self, q: np.ndarray, positions: tuple, forces: np.ndarray) -> np.ndarray:
        """(n_effects,) effects [SI] for q (N,), positions (floats) [m] and forces
        [N, + down]."""
        if positions != self._key:
            self._b = self._unit_force_effects(positions)
            self._key = positions
        return self.effects.modal @ q + forces @ self._b

    def _unit_force_effects(self, positions: tuple) -> np.ndarray:
        """B (len(positions), n_effects): the effects of a unit downward force at
        each position with q = 0."""
        effects = self.effects
        if not self.corrected:
            return np.zeros((len(positions), effects.modal.shape[0]))
        basis = effects.basis
        return effects.influence(positions) \
            + (basis.shapes(positions) / basis.omega**2) @ effects.modal.T


class BridgeStepper(_Holder):
    """A ``BridgeSubsystem`` and its state; inputs: contact point positions [m] and
    forces [N, + down], any number of points and any ``ModalBasis``."""

    _kind = BridgeSubsystem

    def __init__(self, basis: ModalBasis, dt: float, beta: float, gamma: float):
        super().__init__(basis, dt, beta, gamma, basis.n_modes, basis.n_modes)
        self.shapes = ShapeCache(basis)
        self.start(np.zeros(1), np.zeros(1))

    @staticmethod
    def _linear_step(system):
        # the modal integrator's step under a modal load (the subsystem's own
        # step composes it with the load of point forces)
        return system.integrator.step

    def _modal_load(self, positions, forces) -> np.ndarray:
        return -(np.asarray(forces, dtype=float) @ self.shapes(tuple(map(float, positions))))

    def start(self, positions, forces) -> None:
        self.x = _pack(self.system.initial_state(positions, forces))

    def step(self, positions, forces) -> None:
        self._advance(self._modal_load(positions, forces))

    def deflection(self, x) -> float:
        """w(x) [m, up +] for the current modal state."""
        return self.system.deflection(self.state, x)

    def deflections(self, positions) -> np.ndarray:
        """w at a few positions (floats) [m, up +], shapes shared with the load."""
        return self.shapes(tuple(positions)) @ self.x[:self.n_dof]

