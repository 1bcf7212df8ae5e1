"""Unilateral tyre contact: a wheel can leave the road or the deck.

A tyre pushes, it never pulls. With the spring part S_i = W_i + k_t (y_c - y_t)
and the contact force F_i = S_i + c_t (y_c' - y_t') of wheel i (docs/physics.md,
section 3), a wheel on the road stays on while F_i > 0 and lifts off when F_i
reaches 0; an airborne wheel exerts no force (its axle flies under its
unbalanced weight) and touches down when the gap closes, S_i reaching 0 from
below, with F_i > 0 (without tyre damping S = F). Between switches the coupled
system is the linear one of ``coupled`` with the airborne wheels' tyres removed
(``coupled.coupled_system`` with ``active``), stepped by condensed solves
(``coupled.CondensedSystem``: O(N n_w) a step, any mode count).

The Newmark step (the run's beta, gamma) goes from t_{j-1} to t_j with the
current contact set; if a wheel's indicator (F on the road, min(S, F) in the
air) changes sign over the step, the switching time is found by regula falsi
(Illinois) on the length of a substep from the step's start, the step is split
there, the wheel switches, the acceleration is re-balanced at the switching
time, and the rest of the step is taken with the new set. The result keeps the
order of the scheme. A step that starts with every wheel on the road is first
tried as the linear solver takes it (``coupled.linear_chunks``: its step
operator, one matrix-vector product, or its condensed factors); only a step
with a wheel in the air, or one in which a wheel would pull, is factored anew.
SI units; positive forces push the deck down.

While every wheel is on the road the two contact models are the same equations,
so ``simulate_vbi_unilateral`` first marches the linear model (the fast batched
operators of ``monolithic.integrate_vbi``) and takes the event-located steps
only from the step before the first at which a linear contact force falls below
the event tolerance: a crossing without lift-off costs one linear run.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .coupled import (CondensedSystem, EffectiveFactors, coupled_constant_matrices,
                      initial_displacement_acceleration, linear_chunks, road_inputs)
from .crossing import Crossing
from .monolithic import coupled_contact_forces, integrate_vbi, vbi_result
from .newmark import NewmarkCoefficients
from .results import Result

__all__ = ["ContactHistory", "integrate_vbi_unilateral", "located_step",
           "simulate_vbi_unilateral"]

EVENT_TOLERANCE = 1e-9
"""Indicator tolerance, a fraction of the wheel's static load W: a switch is
located to |indicator| <= EVENT_TOLERANCE W."""
MAX_EVENTS_PER_STEP = 8
"""Most switches one wheel may make within one time step (more is chatter)."""
GRID_BLOCK = 32
"""Steps ahead whose factors are built at once for a contact set with a wheel
in the air (``_System.grid_step``)."""
MIN_SUBSTEP = 1e-6
"""Shortest substep, a fraction of dt: a switch closer than that to the start or
the end of a step is put there. (A Newmark step of length h divides by h^2: a
substep of 1e-9 dt would amplify round-off in the acceleration by 1e18.)"""


@dataclass(frozen=True)
class ContactHistory:
    """The unilateral crossing: states on the grid t_n = n dt and the events."""

    z: np.ndarray
    """(n_t, n) displacements [vehicle DOFs, q]."""
    zd: np.ndarray
    """(n_t, n) velocities."""
    zdd: np.ndarray
    """(n_t, n) accelerations (after any switch at t_n)."""
    active: np.ndarray
    """(n_t, n_w) bool: wheel on the road or deck at t_n."""
    events: tuple
    """(time [s], wheel index, ``"lift-off"`` or ``"touchdown"``), in order."""

    @property
    def lift_offs(self) -> int:
        return sum(1 for e in self.events if e[2] == "lift-off")


class _System:
    """The coupled system of a crossing at any time and contact set, stepped and
    balanced by condensed solves (``coupled.CondensedSystem``)."""

    def __init__(self, crossing: Crossing):
        self.crossing = crossing
        self.mass, self.damping0, self.stiffness0 = coupled_constant_matrices(crossing)
        run = crossing.scenario.run
        self.beta, self.gamma = run.beta, run.gamma
        self.speed = crossing.wheel_speed            # (n_w,) signed, per wheel
        self.vehicle = crossing.vehicle
        self.nv = crossing.vehicle.n_dof
        self.condensed = CondensedSystem(crossing)
        self.grid = NewmarkCoefficients(crossing.dt, self.beta, self.gamma)
        self._blocks = {}

    def grid_step(self, state, j: int, active):
        """The whole step to t_j with the contact set ``active``, by factors built
        for ``GRID_BLOCK`` steps ahead at once per contact set (kept while the
        set recurs), as the linear steps are."""
        key = np.asarray(active, dtype=bool).tobytes()
        block = self._blocks.get(key)
        if block is None or not block[0] <= j < block[0] + block[1].schur_inverse.shape[0]:
            c = self.crossing
            steps = np.arange(j, min(j + GRID_BLOCK, c.t.size))
            block = (j, self.condensed.factors(self.grid, c.shapes[steps], c.slopes[steps],
                                               active))
            self._blocks[key] = block
        return self.condensed.step(self.grid, block[1].at(j - block[0]), state,
                                   self.tyre_loads(self.inputs(0.0, j)), active)

    def inputs(self, t: float, j: int | None = None):
        """(phi, dphi, r, r') under the wheels at time t (grid arrays at step j)."""
        c = self.crossing
        if j is not None:
            return c.shapes[j], c.slopes[j], c.road[j], c.road_rate[j]
        x = c.positions_at(t)
        return (c.basis.shapes(x), c.basis.slopes(x)) + c.road_at(x)

    def tyre_loads(self, inputs):
        """g = k r + c r' (n_w,) [N]: the road's load on the tyres."""
        veh = self.vehicle
        return veh.contact_stiffness * inputs[2] + veh.contact_damping * inputs[3]

    def step(self, state, h: float, inputs, active):
        """Newmark step of length h to the time of ``inputs``."""
        co = NewmarkCoefficients(h, self.beta, self.gamma)
        phi, dphi = inputs[0], inputs[1]
        factors = self.condensed.factors(co, phi, dphi, active)
        return self.condensed.step(co, factors, state, self.tyre_loads(inputs), active)

    def balanced(self, state, inputs, active):
        """The state with its acceleration from the equation of motion."""
        u, v, _ = state
        return u, v, self.condensed.acceleration(inputs[0], inputs[1],
                                                 self.tyre_loads(inputs), active, u, v)

    def indicators(self, state, inputs, active):
        """Per wheel: F on the road, min(S, F) in the air [N] (contact wanted > 0)."""
        u, v, _ = state
        phi, dphi, r, rdot = inputs
        veh = self.vehicle
        q, qd = u[self.nv:], v[self.nv:]
        yc = phi @ q + r
        ycd = phi @ qd + self.speed * (dphi @ q) + rdot
        d = veh.contact_dof
        spring = veh.static_loads + veh.contact_stiffness * (yc - u[d])
        force = spring + veh.contact_damping * (ycd - v[d])
        return np.where(active, force, np.minimum(spring, force))


def _violated(ind, active, tol):
    return np.where(active, ind < -tol, ind > tol)


def integrate_vbi_unilateral(crossing: Crossing, linear=None, chunks=None) -> ContactHistory:
    """Newmark integration of the coupled system with unilateral tyres, from rest
    in static equilibrium on the road (every wheel on it) at t = 0.

    ``linear``: optionally the histories (z, z', z''), each (n_t, n), of the same
    crossing with linear tyres (``monolithic.integrate_vbi``). The steps before
    the first at which one of their contact forces is below -EVENT_TOLERANCE W are
    taken from them: on those steps this integrator accepts every step unsplit,
    so it would compute the same states (to round-off). ``chunks``: optionally
    the linear step data (``coupled.linear_chunks``) of a crossing with the same
    kinematics (they do not depend on the road)."""
    system = _System(crossing)
    n_t, n = crossing.t.size, system.mass.shape[0]
    nw = system.vehicle.n_wheels
    tol = EVENT_TOLERANCE * system.vehicle.static_loads
    act = np.ones((n_t, nw), dtype=bool)
    events = []
    active = np.ones(nw, dtype=bool)
    dt = crossing.dt
    if linear is None:
        z, zd, zdd = (np.zeros((n_t, n)) for _ in range(3))
        z[0], zdd[0] = initial_displacement_acceleration(crossing, system.mass,
                                                         system.damping0, system.stiffness0)
        first = 1
    else:
        z, zd, zdd = (np.array(a, dtype=float, copy=True) for a in linear)
        first = _first_pulling_step(crossing, z, zd, tol)
        if first >= n_t:
            return ContactHistory(z=z, zd=zd, zdd=zdd, active=act, events=())
    for j, linear_step in _linear_steps(crossing, system, first, chunks):
        t_end = crossing.t[j]
        end_inputs = system.inputs(t_end, j)
        tau, state = crossing.t[j - 1], (z[j - 1], zd[j - 1], zdd[j - 1])
        # the whole step with the current contact set: every wheel on the road,
        # the linear one (built in batches, one product), else by the factors of
        # the set built a block ahead; kept unless a wheel would switch
        trial = linear_step(state) if active.all() else system.grid_step(state, j, active)
        if not np.any(_violated(system.indicators(trial, end_inputs, active), active, tol)):
            z[j], zd[j], zdd[j] = trial
            act[j] = active
            continue
        state, active, switched = located_step(system, state, tau, t_end, end_inputs,
                                               active, tol, MIN_SUBSTEP * dt, trial=trial)
        events.extend(switched)
        z[j], zd[j], zdd[j] = state
        act[j] = active
    return ContactHistory(z=z, zd=zd, zdd=zdd, active=act, events=tuple(events))


def _linear_steps(crossing: Crossing, system: _System, first: int, chunks=None):
    """Yields (j, step) for j = first .. n_t - 1: ``step(state)`` is the Newmark
    step to t_j with every tyre on the road, (z, z', z'') at t_{j-1} -> at t_j,
    as the linear solver takes it (``chunks`` as from ``coupled.linear_chunks``,
    else built by it from step ``first`` on): one matrix-vector product by the
    operator T_j, or one condensed solve with the step's factors, instead of
    factoring the step anew."""
    n = system.mass.shape[0]
    damped = road_inputs(crossing) > crossing.vehicle.n_wheels
    condensed = system.condensed
    co = NewmarkCoefficients(crossing.dt, system.beta, system.gamma)
    if chunks is None:
        chunks = linear_chunks(crossing, first=first)
    for a, ops in chunks:
        factored = isinstance(ops, EffectiveFactors)
        for j in range(max(a, first), a + (ops.schur_inverse.shape[0] if factored
                                           else len(ops))):
            if factored:
                def step(state, f=ops.at(j - a), j=j):
                    return condensed.step(co, f, state,
                                          system.tyre_loads(system.inputs(0.0, j)))
            else:
                inputs = [[1.0], crossing.road[j]] + ([crossing.road_rate[j]] if damped
                                                      else [])

                def step(state, t_j=ops[j - a], inputs=inputs):
                    s = t_j @ np.concatenate(list(state) + inputs)
                    return s[:n], s[n:2 * n], s[2 * n:]
            yield j, step


def _first_pulling_step(crossing: Crossing, z, zd, tol) -> int:
    """The first step index at which a linear contact force of the histories is
    below -tol (n_t if none): where the unilateral run may first differ."""
    forces = coupled_contact_forces(crossing, z, zd)
    pulling = np.flatnonzero(np.any(forces < -tol, axis=1))
    return int(pulling[0]) if pulling.size else crossing.t.size


def _root(system: _System, state, tau, h, active, i, g0, g1, tol, h_min):
    """(theta, state, inputs): the fraction theta of the substep at which wheel
    i's indicator crosses zero (Illinois regula falsi on [0, 1]; g0 at the
    start, g1 at the end), 0 or 1 when it is within
    h_min [s] of the start or the end; with the substep's state and inputs at
    theta where they were computed (else None, None)."""
    sign = 1.0 if active[i] else -1.0            # root of sign * g, negative at the end
    a, fa, b, fb = 0.0, sign * g0, 1.0, sign * g1
    if fa <= 0.0:                                # already violated at the start
        return 0.0, None, None
    side = 0
    theta, trial, inputs = b, None, None
    for _ in range(60):
        theta = (a * fb - b * fa) / (fb - fa)
        if theta * h <= h_min:                   # at the start
            return 0.0, None, None
        if (1.0 - theta) * h <= h_min:           # at the end
            return 1.0, None, None
        inputs = system.inputs(tau + theta * h)
        trial = system.step(state, theta * h, inputs, active)
        f = sign * system.indicators(trial, inputs, active)[i]
        if abs(f) <= tol or (b - a) * h <= h_min:
            break
        if f > 0.0:
            a, fa = theta, f
            if side == 1:
                fb *= 0.5
            side = 1
        else:
            b, fb = theta, f
            if side == -1:
                fa *= 0.5
            side = -1
    # end on the switching side, so the switch is consistent
    if not 0.0 <= theta <= 1.0:
        return min(max(theta, 0.0), 1.0), None, None
    return theta, trial, inputs


def simulate_vbi_unilateral(crossing: Crossing, chunks=None) -> Result:
    """The coupled crossing with unilateral tyres (monolithic Newmark with located
    switches). Contact forces are zero while a wheel is airborne; ``info`` holds
    ``contact = "unilateral"``, ``lift_offs`` (count), ``wheel_lift_off`` and
    ``contact_events``: every located switch in time order, a list of (time [s],
    wheel name, ``"lift-off"`` or ``"touchdown"``), the time the instant the
    switch was located at within its step (to the indicator tolerance, not the
    grid time), so a wheel's lift-off and touchdown times are its entries; the
    arrays add ``<wheel>_contact`` (1 on the road, 0 airborne, on the grid).
    Marches the linear model up to the first step at which a linear tyre would
    pull (see ``integrate_vbi_unilateral``); ``chunks``: optionally the linear
    step data of a crossing with the same kinematics (``coupled.linear_chunks``),
    built once for many roads."""
    h = integrate_vbi_unilateral(crossing, linear=integrate_vbi(crossing, chunks),
                                 chunks=chunks)
    names = crossing.vehicle.wheel_names
    events = [(t, names[i], kind) for t, i, kind in h.events]
    result = vbi_result(crossing, h.z, h.zd, h.zdd, active=h.active, contact="unilateral",
                        lift_offs=h.lift_offs, contact_events=events)
    return result


def located_step(system, state, tau: float, t_end: float, end_inputs, active, tol,
                 h_min: float, trial=None):
    """One Newmark step from ``tau`` to ``t_end`` with the contact switches in it
    located and the step split there (the module docstring's scheme).

    ``system`` provides ``step(state, h, inputs, active)``, ``inputs(t)``,
    ``indicators(state, inputs, active)`` and ``balanced(state, inputs, active)``
    (the coupled system here; the vehicle alone on given contact displacements in
    ``subsystems.VehicleContacts``); ``state`` is (u, v, a) at ``tau``,
    ``end_inputs`` = ``system.inputs(t_end)``, ``active`` the wheels on the road,
    ``tol`` the indicator tolerance per wheel [N], ``h_min`` the shortest substep
    [s]; ``trial``: optionally the whole step with ``active`` already taken
    (the state at t_end). Returns (state at t_end, active set there, events
    [(time, wheel index, "lift-off" | "touchdown")]). Raises RuntimeError on
    chatter (more than ``MAX_EVENTS_PER_STEP`` switches per wheel)."""
    events = []
    nw = len(active)
    start_inputs = None                              # system.inputs(tau), once known
    for _ in range(MAX_EVENTS_PER_STEP * nw + 1):
        h = t_end - tau
        if h <= h_min:                               # switched at the end of the step
            break
        if trial is None:
            trial = system.step(state, h, end_inputs, active)
        g1 = system.indicators(trial, end_inputs, active)
        bad = _violated(g1, active, tol)
        if not np.any(bad):
            state = trial
            break
        if start_inputs is None:
            start_inputs = system.inputs(tau)
        g0 = system.indicators(state, start_inputs, active)
        # earliest switching time among the violating wheels
        best, first, at_best = None, None, (None, None)
        for i in np.flatnonzero(bad):
            theta, sub, sub_inputs = _root(system, state, tau, h, active, i, g0[i], g1[i],
                                           tol[i], h_min)
            if best is None or theta < best:
                best, first, at_best = theta, i, (sub, sub_inputs)
        if (1.0 - best) * h <= h_min:                # at the end of the step
            t_sw, sw_inputs, state = t_end, end_inputs, trial
        elif best * h > h_min:
            t_sw = tau + best * h
            sub, sw_inputs = at_best
            if sub is None:
                sw_inputs = system.inputs(t_sw)
                sub = system.step(state, best * h, sw_inputs, active)
            state = sub
        else:                                        # at its start
            t_sw, sw_inputs = tau, start_inputs
        ind = system.indicators(state, sw_inputs, active)
        flip = np.where(active, ind <= tol, ind >= -tol) & bad
        flip[first] = True
        for i in np.flatnonzero(flip):
            events.append((float(t_sw), int(i), "lift-off" if active[i] else "touchdown"))
        active = active ^ flip
        state = system.balanced(state, sw_inputs, active)
        tau, start_inputs, trial = t_sw, sw_inputs, None
    else:
        raise RuntimeError(f"unilateral contact: more than {MAX_EVENTS_PER_STEP} "
                           f"switches per wheel in the step to t = {t_end:.6g} s "
                           "(chatter); use a smaller Run.time_step")
    return state, active, events
