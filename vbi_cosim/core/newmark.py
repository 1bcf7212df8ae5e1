"""Newmark-beta time integration.

For M u'' + C u' + K u = f the step n -> n+1 solves

    (K + a0 M + a1 C) u_{n+1} = f_{n+1} + M (a0 u_n + a2 v_n + a3 a_n)
                                        + C (a1 u_n + a4 v_n + a5 a_n)

then updates a_{n+1}, v_{n+1}. Average acceleration (beta = 1/4, gamma = 1/2) is
unconditionally stable and second-order accurate.

The step is affine in the state s_n = [u_n, v_n, a_n] and in the load, so for a
load f_{n+1} = L_{n+1} l (l a vector of load inputs) it is one matrix,
s_{n+1} = T_{n+1} [s_n, l] (``step_operators``); systems that change in time get one
T per step, built many at once.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

__all__ = ["LinearNewmark", "NewmarkCoefficients", "State", "reduced_step_operators",
           "step_operators"]


@dataclass(frozen=True)
class NewmarkCoefficients:
    """The integration constants of a step dt [s]."""

    dt: float
    beta: float = 0.25
    gamma: float = 0.5

    @property
    def a0(self): return 1.0 / (self.beta * self.dt**2)
    @property
    def a1(self): return self.gamma / (self.beta * self.dt)
    @property
    def a2(self): return 1.0 / (self.beta * self.dt)
    @property
    def a3(self): return 0.5 / self.beta - 1.0
    @property
    def a4(self): return self.gamma / self.beta - 1.0
    @property
    def a5(self): return self.dt * (0.5 * self.gamma / self.beta - 1.0)

    def effective_matrix(self, m, c, k):
        """K + a0 M + a1 C (matrices, or the diagonals of a diagonal system)."""
        return k + self.a0 * m + self.a1 * c

    def history_terms(self, u, v, a):
        """(a0 u + a2 v + a3 a, a1 u + a4 v + a5 a): what M and C multiply in the
        right-hand side from step n."""
        return (self.a0 * u + self.a2 * v + self.a3 * a,
                self.a1 * u + self.a4 * v + self.a5 * a)

    def history(self, m, c, u, v, a):
        """The right-hand side terms from step n (everything but f_{n+1})."""
        of_mass, of_damping = self.history_terms(u, v, a)
        return m @ of_mass + c @ of_damping

    def update(self, u_new, u, v, a):
        """Velocity and acceleration at n+1 from the new displacement."""
        a_new = self.a0 * (u_new - u) - self.a2 * v - self.a3 * a
        v_new = v + self.dt * ((1.0 - self.gamma) * a + self.gamma * a_new)
        return v_new, a_new


def step_operators(coefficients: NewmarkCoefficients, m, c, k, load) -> np.ndarray:
    """Newmark steps as matrices: s_j = T_j [s_{j-1}, l_j] with s = [u, v, a].

    ``m``, ``c``, ``k``: (n, n) or stacked (n_steps, n, n), the system at t_j (each
    may be constant or stacked); ``load``: (n_steps, n, n_l), f_j = L_j l_j. Returns
    T (n_steps, 3n, 3n + n_l): rows u_j = K_eff^-1 (H [s_{j-1}] + L_j l_j) with the
    history operator H = [a0 M + a1 C, a2 M + a4 C, a3 M + a5 C], then a_j =
    a0 (u_j - u_{j-1}) - a2 v_{j-1} - a3 a_{j-1} and v_j = v_{j-1} + dt ((1 - gamma)
    a_{j-1} + gamma a_j) (``_rate_rows``). Raises numpy.linalg.LinAlgError if an
    effective matrix is singular.
    """
    co = coefficients
    nt, n = load.shape[0], load.shape[1]
    top = np.empty((nt, 3 * n, 3 * n + load.shape[-1]))
    _solved_history_and_load(co, m, c, k, load, top[:, :n, :3 * n], top[:, :n, 3 * n:])
    _rate_rows(co, top[:, :n], top[:, n:2 * n], top[:, 2 * n:], None)
    return top


def reduced_step_operators(coefficients: NewmarkCoefficients, m, c, k, load,
                           inertia) -> np.ndarray:
    """The displacement and velocity rows of Newmark steps whose previous
    acceleration is a given linear map of the inputs (the same step as
    ``step_operators``, on other inputs):

        [u_j, v_j] = T_j x,   u_{j-1} = x[:n], v_{j-1} = x[n:2n],
        M a_{j-1} = P_j x,    f_j = L_j x[-n_l:].

    ``m``, ``c``, ``k`` as ``step_operators``; ``load`` (n_steps, n, n_l) on the
    last n_l inputs; ``inertia`` P_j (n_steps, n, n_x), n_x >= 2n + n_l, the
    inertia force of step j - 1 (e.g. Q - C v - K u from its equilibrium).
    Returns T (n_steps, 2n, n_x): the rows u_j, v_j of ``step_operators``' T_j
    applied to the map [x[:n], x[n:2n], M^-1 P_j x, L_j x[-n_l:]] of its inputs
    (K_eff^-1 H first, as there, so the round-off follows that of the full step;
    the acceleration rows are not formed). Raises numpy.linalg.LinAlgError if an
    effective or the mass matrix is singular."""
    co = coefficients
    nt, n, nx = inertia.shape
    acceleration = _mass_solve(m, inertia)
    w, g = _solved_history_and_load(co, m, c, k, load)
    out = np.empty((nt, 2 * n, nx))
    np.matmul(w[..., 2 * n:], acceleration, out=out[:, :n])
    out[:, :n, :2 * n] += w[..., :2 * n]
    out[:, :n, nx - load.shape[-1]:] += g
    _rate_rows(co, out[:, :n], out[:, n:], np.empty((nt, n, nx)), acceleration)
    return out


def _solved_history_and_load(co: NewmarkCoefficients, m, c, k, load, history_out=None,
                             load_out=None):
    """(K_eff^-1 H, K_eff^-1 L) (n_steps, n, 3n), (n_steps, n, n_l): the
    displacement rows of a step on [u, v, a] of the step before and on the load
    inputs (into the given arrays if any)."""
    inverse = np.linalg.inv(co.effective_matrix(m, c, k))
    return (np.matmul(inverse, _history_operator(co, m, c), out=history_out),
            np.matmul(inverse, load, out=load_out))


def _mass_solve(m, rhs) -> np.ndarray:
    """M^-1 rhs (rhs (..., n, n_x)); a diagonal (n, n) M by its reciprocals (the same
    numbers as the product with inv(M), without the product)."""
    if m.ndim == 2 and not np.any(m - np.diag(np.diagonal(m))):
        return rhs * (1.0 / np.diagonal(m))[:, None]
    return np.linalg.inv(m) @ rhs


def _history_operator(co: NewmarkCoefficients, m, c) -> np.ndarray:
    """H = [a0 M + a1 C, a2 M + a4 C, a3 M + a5 C]: what multiplies [u, v, a] of
    step n in the right-hand side of step n + 1 (n, 3n) or stacked."""
    return np.concatenate(np.broadcast_arrays(co.a0 * m + co.a1 * c, co.a2 * m + co.a4 * c,
                                              co.a3 * m + co.a5 * c), axis=-1)


def _rate_rows(co: NewmarkCoefficients, disp, vel, acc, acceleration) -> None:
    """The acceleration and velocity rows of a step from its displacement rows
    ``disp`` (n_steps, n, n_x), written into ``acc`` and ``vel``:
    a_j = a0 (u_j - u_{j-1}) - a2 v_{j-1} - a3 a_{j-1}, v_j = v_{j-1} + dt ((1 -
    gamma) a_{j-1} + gamma a_j), with u_{j-1}, v_{j-1} the first 2n inputs and
    a_{j-1} the next n (``acceleration`` None) or the map ``acceleration``."""
    n = disp.shape[1]
    i = np.arange(n)
    np.multiply(disp, co.a0, out=acc)
    acc[:, i, i] -= co.a0
    acc[:, i, n + i] -= co.a2
    if acceleration is None:
        acc[:, i, 2 * n + i] -= co.a3
    else:
        acc -= co.a3 * acceleration
    np.multiply(acc, co.dt * co.gamma, out=vel)
    vel[:, i, n + i] += 1.0
    if acceleration is None:
        vel[:, i, 2 * n + i] += co.dt * (1.0 - co.gamma)
    else:
        vel += co.dt * (1.0 - co.gamma) * acceleration


@dataclass
class State:
    """Displacement, velocity, acceleration of a second-order system."""

    u: np.ndarray
    v: np.ndarray
    a: np.ndarray

    def copy(self) -> "State":
        return State(self.u.copy(), self.v.copy(), self.a.copy())


class LinearNewmark:
    """Newmark integrator of a constant system M u'' + C u' + K u = f(t),
    factorised once."""

    def __init__(self, m, c, k, coefficients: NewmarkCoefficients):
        self.m, self.c, self.k = (np.asarray(x, dtype=float) for x in (m, c, k))
        self.coefficients = coefficients
        self._lu = scipy.linalg.lu_factor(coefficients.effective_matrix(self.m, self.c, self.k))

    def initial_state(self, u0, v0, f0) -> State:
        """State at t0 with the acceleration that satisfies the equation at t0."""
        u0 = np.array(u0, dtype=float)
        v0 = np.array(v0, dtype=float)
        a0 = np.linalg.solve(self.m, np.asarray(f0, dtype=float) - self.c @ v0 - self.k @ u0)
        return State(u0, v0, a0)

    def static_state(self, f0) -> State:
        """At rest in static equilibrium under f0: K u0 = f0, u0' = 0, and u0'' from
        the equation (zero to round-off)."""
        f0 = np.asarray(f0, dtype=float)
        u0 = np.linalg.solve(self.k, f0)
        return State(u0, np.zeros_like(u0), np.linalg.solve(self.m, f0 - self.k @ u0))

    def step(self, state: State, f_next) -> State:
        """The state one step dt later under the load f_next at t + dt."""
        co = self.coefficients
        rhs = np.asarray(f_next, dtype=float) + co.history(self.m, self.c, state.u, state.v,
                                                           state.a)
        u = scipy.linalg.lu_solve(self._lu, rhs)
        v, a = co.update(u, state.u, state.v, state.a)
        return State(u, v, a)
