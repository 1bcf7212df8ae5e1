"""The coupled VBI system of a crossing and its Newmark step operators.

Coupled unknowns z = [vehicle DOFs, q_1..q_N] (vehicle DOFs as ``vehicle``, modal
coordinates of mass-normalised modes, up positive). For each wheel i with mode
shapes phi (zero off the span), slopes phi', contact stiffness k, damping c, contact
DOF d, signed speed v (``Crossing.wheel_speed``: the wheel's speed times its
vehicle's direction, so d/dt phi(x(t)) = v phi'):

    K[d, q] -= k phi^T + c v phi'^T     K[q, d] -= k phi     K[q, q] += k phi phi^T + c v phi phi'^T
    C[d, q] -= c phi^T                  C[q, d] -= c phi     C[q, q] += c phi phi^T
    Q[d]    += k r + c r'               Q[q]    -= phi (W + k r + c r')

(r' = v dr/dx with the signed v), the equations of docs/physics.md, section 5, with
K(t), C(t), Q(t) rebuilt at each step (``coupled_system_at``, or ``coupled_stacks``
for many steps).

Step operators: the Newmark step is affine in the state s_{j-1} = [z, z', z''] and
in the road under the wheels at t_j, so with x_{j-1} = [s_{j-1}, 1, r_j, r'_j] a
step is s_j = T_j x_{j-1} (``newmark.step_operators`` of the coupled system at t_j,
with Q(t_j) = L_j [1, r_j, r'_j] split into its static-load and road parts). T_j does
not depend on the road, so every roughness realisation of a speed shares it; all T_j
of a stretch of steps are built at once (batched LAPACK), and a step is one matrix
product (``march``).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.linalg

from . import newmark
from .crossing import Crossing
from .newmark import NewmarkCoefficients

__all__ = [
    "OPERATOR_CHUNK", "CondensedSystem", "EffectiveFactors", "coupled_constant_matrices", "coupled_stacks", "coupled_system",
    "CONDENSED_FROM", "coupled_system_at", "condensed_march_pays",
    "factor_chunks", "linear_chunks", "march_condensed",
    "initial_displacement_acceleration", "initial_state", "march", "newmark_coefficients",
    "operator_chunks", "reduced_step_operators", "road_inputs", "state_buffer",
    "step_operators", "wheels_on_span",
]

OPERATOR_CHUNK = 512
"""Steps whose operators are built together (bounds the memory: ~15 kB a step)."""


class EffectiveFactors(NamedTuple):
    """K_eff = K + a0 M + a1 C of the coupled system at given wheel inputs,
    factored for ``CondensedSystem.solve`` (each array with a leading axis of
    steps where stacked by ``factor_chunks``; ``at`` takes one step's):
    ``schur_inverse`` (nv, nv) the inverse of the vehicle block condensed onto
    the vehicle DOFs, ``capacitance_inverse`` (n_w, n_w) (I + P Phi^T)^-1,
    ``load_map`` P = W D^-1 (n_w, N), ``shapes`` Phi (n_w, N), ``kappa`` (n_w,)
    the effective tyre stiffness k + a1 c of the wheels on the road (0 in the
    air), ``diagonal_inverse`` (N,) D^-1 of the modal block."""

    schur_inverse: np.ndarray
    capacitance_inverse: np.ndarray
    load_map: np.ndarray
    shapes: np.ndarray
    kappa: np.ndarray
    diagonal_inverse: np.ndarray

    def at(self, i: int) -> "EffectiveFactors":
        """The factors of step i of stacked factors."""
        return EffectiveFactors(self.schur_inverse[i], self.capacitance_inverse[i],
                                self.load_map[i], self.shapes[i], self.kappa,
                                self.diagonal_inverse)


class CondensedSystem:
    """The coupled system as its parts: the vehicle block (nv, nv), the diagonal
    modal block (N,) and the wheel coupling, rank n_w (the module docstring's
    terms). A Newmark step solves K_eff u = f with

        K_eff = [[A_v, -S W], [-Phi^T kappa S^T, D + Phi^T W]],
        W = kappa Phi + sigma Phi'  (n_w, N),  kappa = k + a1 c,  sigma = c v,

    A_v = K_v + a0 M_v + a1 C_v (with the tyres of the wheels on the road), D =
    omega^2 + a0 + a1 2 zeta omega and S the (nv, n_w) selection of the contact
    DOFs, by eliminating the modal block with the Woodbury identity: G^-1 =
    D^-1 - D^-1 Phi^T (I + P Phi^T)^-1 P, P = W D^-1, and the condensed vehicle
    block A_v - S (I + P Phi^T)^-1 P Phi^T kappa S^T. A solve costs
    O(N n_w + nv^2) after an O(N n_w^2 + nv^3) factoring, instead of
    O((nv + N)^3) (no (n, n) matrix is formed); the numbers are those of a dense
    solve to round-off (the tests bound it)."""

    def __init__(self, crossing: Crossing):
        vehicle, basis = crossing.vehicle, crossing.basis
        self.nv, self.n_modes, self.n_wheels = vehicle.n_dof, basis.n_modes, vehicle.n_wheels
        self.vehicle = vehicle
        self.select = vehicle.selection()
        self.contact = vehicle.contact_dof
        self.modal_damping = np.broadcast_to(2.0 * basis.damping_ratio * basis.omega,
                                             basis.omega.shape).copy()
        self.modal_stiffness = basis.omega**2
        self.speed = crossing.wheel_speed
        self.damped = bool(np.any(vehicle.contact_damping))
        self.inertia = np.hstack([vehicle.mass, vehicle.damping])   # [M_v, C_v]

    def factors(self, co: NewmarkCoefficients, phi, dphi, active=None) -> EffectiveFactors:
        """The ``EffectiveFactors`` of the step constants ``co`` with the wheels'
        mode shapes and slopes phi, dphi ((n_w, N), or stacked (n_s, n_w, N));
        ``active`` (n_w,) bool: the wheels on the road (None: all)."""
        veh = self.vehicle
        kt, ct = veh.contact_stiffness, veh.contact_damping
        a_v = co.effective_matrix(veh.mass, veh.damping, veh.stiffness)
        kappa = kt + co.a1 * ct
        sigma = ct * self.speed
        if active is not None:
            off = ~np.asarray(active, dtype=bool)
            if np.any(off):
                a_v = a_v.copy()
                a_v[self.contact[off], self.contact[off]] -= kappa[off]
                kappa, sigma = kappa * ~off, sigma * ~off
        d_inv = 1.0 / co.effective_matrix(1.0, self.modal_damping, self.modal_stiffness)
        w = kappa[:, None] * phi
        if self.damped:
            w = w + sigma[:, None] * dphi
        p = w * d_inv
        cap = p @ np.swapaxes(phi, -1, -2)
        cap_inv = np.linalg.inv(cap + np.eye(self.n_wheels))
        s = self.select
        schur = a_v - s @ ((cap_inv @ cap) * kappa) @ s.T
        return EffectiveFactors(np.linalg.inv(schur), cap_inv, p, phi, kappa, d_inv)

    def solve(self, f: EffectiveFactors, rhs: np.ndarray, out: np.ndarray) -> np.ndarray:
        """out = K_eff^-1 rhs (each (n,); rhs is overwritten)."""
        nv, d = self.nv, self.contact
        fv, fq = rhs[:nv], rhs[nv:]
        fv[d] += f.capacitance_inverse @ (f.load_map @ fq)
        xv = np.dot(f.schur_inverse, fv, out=out[:nv])
        fq += (f.kappa * xv[d]) @ f.shapes
        xq = np.multiply(fq, f.diagonal_inverse, out=out[nv:])
        xq -= ((f.capacitance_inverse @ (f.load_map @ fq)) @ f.shapes) * f.diagonal_inverse
        return out

    def step(self, co: NewmarkCoefficients, factors: EffectiveFactors, state, g,
             active=None, out=None) -> np.ndarray:
        """The Newmark step (constants ``co``) from ``state`` [z, z', z''] (3, n)
        to the time of the wheel inputs of ``factors``: the road's load on the
        tyres g = k r + c r' (n_w,) [N], ``active`` the wheels on the road (None:
        all; ``factors`` of the same, unstacked). Returns the new [z, z', z'']
        (3, n) (into ``out`` if given)."""
        state = np.asarray(state)
        phi = factors.shapes
        history = self._history(co) @ state          # [a0 z + a2 z' + a3 z'', a1 z + ...]
        f = self._history_force(history, phi, active)
        self._add_load(f, phi, g, active)
        if out is None:
            out = np.empty_like(state)
        u_new = self.solve(factors, f, out[0])
        # co.update: z''_new = a0 (z_new - z) - a2 z' - a3 z'' = a0 z_new - history[0]
        a_new = np.multiply(u_new, co.a0, out=out[2])
        a_new -= history[0]
        v_new = np.multiply(state[2], co.dt * (1.0 - co.gamma), out=out[1])
        v_new += state[1]
        v_new += (co.dt * co.gamma) * a_new
        return out

    @staticmethod
    def _history(co: NewmarkCoefficients) -> np.ndarray:
        """(2, 3): the history terms of ``NewmarkCoefficients.history_terms`` on
        [z, z', z'']."""
        return np.array([[co.a0, co.a2, co.a3], [co.a1, co.a4, co.a5]])

    def _history_force(self, history, phi, active):
        """M hm + C hc of the coupled system (n,), history = [hm, hc] (2, n);
        wheels in the air without tyre."""
        nv, d = self.nv, self.contact
        ct = self.vehicle.contact_damping
        hc = history[1]
        f = np.empty(hc.shape)
        f[:nv] = self.inertia @ history[:, :nv].ravel()
        np.multiply(hc[nv:], self.modal_damping, out=f[nv:])
        f[nv:] += history[0, nv:]
        if self.damped:
            rho = phi @ hc[nv:]
            if active is None:
                f[d] -= ct * rho
                f[nv:] += (ct * (rho - hc[d])) @ phi
                return f
            on = np.asarray(active, dtype=float)
            ce = ct * on
            f[d] -= ce * rho + ct * (1.0 - on) * hc[d]
            f[nv:] += (ce * (rho - hc[d])) @ phi
        return f

    def _add_load(self, f, phi, g, active) -> None:
        """f += Q (n,) of the wheel inputs (``coupled_system``'s load)."""
        w, d = self.vehicle.static_loads, self.contact
        if active is None:
            f[d] += g
            f[self.nv:] -= (w + g) @ phi
            return
        on = np.asarray(active, dtype=bool)
        f[d] += np.where(on, g, -w)
        f[self.nv:] -= np.where(on, w + g, 0.0) @ phi

    def acceleration(self, phi, dphi, g, active, u, v) -> np.ndarray:
        """z'' = M^-1 (Q - C z' - K z) (n,) of the coupled system at the wheel
        inputs (as ``coupled_system`` with ``active``)."""
        veh, nv, d = self.vehicle, self.nv, self.contact
        kt, ct = veh.contact_stiffness, veh.contact_damping
        on = np.ones(self.n_wheels) if active is None else np.asarray(active, dtype=float)
        off = 1.0 - on
        uq, vq = u[nv:], v[nv:]
        ke, ce = kt * on, ct * on
        wu = ke * (phi @ uq)
        if self.damped:
            wu += ce * self.speed * (dphi @ uq)
        wv = ce * (phi @ vq)
        f = np.zeros(nv + self.n_modes)
        self._add_load(f, phi, g, active)
        f[:nv] -= veh.stiffness @ u[:nv] + veh.damping @ v[:nv]
        f[d] += kt * off * u[d] + ct * off * v[d] + wu + wv
        f[nv:] -= self.modal_stiffness * uq + self.modal_damping * vq
        f[nv:] -= (wu - ke * u[d] + wv - ce * v[d]) @ phi
        f[:nv] = np.linalg.solve(veh.mass, f[:nv])
        return f


def newmark_coefficients(crossing: Crossing) -> NewmarkCoefficients:
    """The Newmark constants of the crossing's run (time step, beta, gamma)."""
    run = crossing.scenario.run
    return NewmarkCoefficients(crossing.dt, run.beta, run.gamma)


def coupled_constant_matrices(crossing: Crossing):
    """(mass, damping, stiffness) of the coupled system without the wheel coupling
    terms, each (n, n) with n = n_dof + N: blockdiag(M_v, I), blockdiag(C_v,
    diag(2 zeta omega)), blockdiag(K_v, diag(omega^2))."""
    vehicle, basis = crossing.vehicle, crossing.basis
    mass = scipy.linalg.block_diag(vehicle.mass, np.eye(basis.n_modes))
    damping = scipy.linalg.block_diag(vehicle.damping,
                                      np.diag(2.0 * basis.damping_ratio * basis.omega))
    stiffness = scipy.linalg.block_diag(vehicle.stiffness, np.diag(basis.omega**2))
    return mass, damping, stiffness


def coupled_system_at(crossing: Crossing, j: int, mass, damping0, stiffness0):
    """(damping, stiffness, load) of the coupled system at time step j: C(t_j),
    K(t_j) (n, n) and Q(t_j) (n,) [N, N m, N / sqrt(kg)], from the constant parts of
    ``coupled_constant_matrices``."""
    return coupled_system(crossing, crossing.shapes[j], crossing.slopes[j],
                          crossing.road[j], crossing.road_rate[j], damping0, stiffness0)


def coupled_system(crossing: Crossing, phi, dphi, r, rdot, damping0, stiffness0,
                   active=None):
    """(damping, stiffness, load) of the coupled system with the wheels' mode
    shapes phi and slopes dphi (n_w, N) and road r, r' (n_w,) under them (at any
    time, e.g. between steps). ``active`` (n_w,) bool marks the wheels on the road
    (None: all): a wheel off it has no tyre spring or dashpot, exerts no force on
    the deck, and its axle carries its unbalanced weight, -W on its hop DOF (the
    DOFs are measured from static equilibrium)."""
    vehicle = crossing.vehicle
    nv = vehicle.n_dof
    speed = crossing.wheel_speed
    kt, ct, d = vehicle.contact_stiffness, vehicle.contact_damping, vehicle.contact_dof
    weights = vehicle.static_loads
    stiffness = stiffness0.copy()
    damping = damping0.copy()
    if active is not None:
        off = ~np.asarray(active, dtype=bool)
        stiffness[d[off], d[off]] -= kt[off]
        damping[d[off], d[off]] -= ct[off]
        kt, ct, weights = kt * ~off, ct * ~off, weights * ~off
    q = slice(nv, None)
    stiffness[d, q] -= kt[:, None] * phi + (ct * speed)[:, None] * dphi
    stiffness[q, d] -= (kt[:, None] * phi).T
    stiffness[q, q] += phi.T @ (kt[:, None] * phi) + (phi.T * speed) @ (ct[:, None] * dphi)
    if np.any(ct):
        damping[d, q] -= ct[:, None] * phi
        damping[q, d] -= (ct[:, None] * phi).T
        damping[q, q] += phi.T @ (ct[:, None] * phi)
    load = np.zeros(stiffness.shape[0])
    load[d] += kt * r + ct * rdot
    load[q] -= phi.T @ (weights + kt * r + ct * rdot)
    if active is not None:
        load[d[off]] -= vehicle.static_loads[off]
    return damping, stiffness, load


def road_inputs(crossing: Crossing) -> int:
    """How many road inputs a step takes: r per wheel, and r' where a wheel has
    contact damping."""
    nw = crossing.vehicle.n_wheels
    return 2 * nw if np.any(crossing.vehicle.contact_damping) else nw


def coupled_stacks(crossing: Crossing, steps, mass, damping0, stiffness0,
                   tyre_loads: bool = False):
    """(damping, stiffness, load split) of the given steps, stacked: C(t_j) (the
    constant ``damping0`` (n, n) when no wheel has contact damping, else
    (len(steps), n, n)), K(t_j) (len(steps), n, n) and L_j (len(steps), n,
    1 + road_inputs) with Q(t_j) = L_j [1, r_j, r'_j]; with ``tyre_loads``, L_j
    (len(steps), n, 1 + n_w) with Q(t_j) = L_j [1, g_j] on the road's load on the
    tyres g_i = k_i r_i + c_i r'_i (the road enters Q only so). The same equations
    as ``coupled_system_at``, vectorised over the steps."""
    vehicle = crossing.vehicle
    nv, nw = vehicle.n_dof, vehicle.n_wheels
    speed = crossing.wheel_speed
    kt, ct, d = vehicle.contact_stiffness, vehicle.contact_damping, vehicle.contact_dof
    damped = bool(np.any(ct))
    phi, dphi = crossing.shapes[steps], crossing.slopes[steps]   # (n, n_w, N)
    phi_t = phi.transpose(0, 2, 1)
    nt, n = phi.shape[0], stiffness0.shape[0]
    kphi = kt[:, None] * phi
    stiffness = np.repeat(stiffness0[None], nt, axis=0)
    stiffness[:, d, nv:] -= kphi + (ct * speed)[:, None] * dphi
    stiffness[:, nv:, d] -= kphi.transpose(0, 2, 1)
    stiffness[:, nv:, nv:] += phi_t @ kphi + (phi_t * speed) @ (ct[:, None] * dphi)
    damping = damping0
    if damped:
        cphi = ct[:, None] * phi
        damping = np.repeat(damping0[None], nt, axis=0)
        damping[:, d, nv:] -= cphi
        damping[:, nv:, d] -= cphi.transpose(0, 2, 1)
        damping[:, nv:, nv:] += phi_t @ cphi
    load = np.zeros((nt, n, 1 + (nw if tyre_loads else road_inputs(crossing))))
    load[:, nv:, 0] = -(phi_t @ vehicle.static_loads)
    if tyre_loads:
        for i in range(nw):
            load[:, d[i], 1 + i] += 1.0
            load[:, nv:, 1 + i] -= phi[:, i]
        return damping, stiffness, load
    for i in range(nw):
        load[:, d[i], 1 + i] += kt[i]
        load[:, nv:, 1 + i] -= kt[i] * phi[:, i]
        if damped:
            load[:, d[i], 1 + nw + i] += ct[i]
            load[:, nv:, 1 + nw + i] -= ct[i] * phi[:, i]
    return damping, stiffness, load


def step_operators(crossing: Crossing, steps, mass, damping0, stiffness0) -> np.ndarray:
    """T_j of the given steps j >= 1, stacked (len(steps), 3n, 3n + 1 + road_inputs):
    s_j = T_j [s_{j-1}, 1, r_j, r'_j] (``newmark.step_operators``)."""
    damping, stiffness, load = coupled_stacks(crossing, steps, mass, damping0, stiffness0)
    return newmark.step_operators(newmark_coefficients(crossing), mass, damping, stiffness,
                                  load)


def reduced_step_operators(crossing: Crossing, steps, mass, damping0,
                           stiffness0) -> np.ndarray:
    """T'_j of the given steps j >= 1 on the displacement-velocity state, stacked
    (len(steps), 2n, 2n + 1 + 2 n_w):

        [z_j, z'_j] = T'_j [z_{j-1}, z'_{j-1}, 1, g_{j-1}, g_j],

    g_j (n_w,) the road's load on the tyres at t_j, g_i = k_i r_i + c_i r'_i [N]
    (``coupled_stacks`` with ``tyre_loads``). The acceleration is not carried:
    z''_{j-1} = M^-1 (Q_{j-1} - C_{j-1} z'_{j-1} - K_{j-1} z_{j-1}) (equilibrium at
    t_{j-1}, which the Newmark acceleration satisfies exactly in exact
    arithmetic) enters as the inertia map of ``newmark.reduced_step_operators``,
    so a step costs a (2n)^2 instead of a (3n)^2 product. The same scheme as
    ``step_operators``; the numbers agree to round-off (the tests bound it). The
    system of each step is built once, for t_j and as t_{j-1} of the next step."""
    steps = np.asarray(steps)
    n = mass.shape[0]
    span = np.union1d(steps - 1, steps)
    damping, stiffness, load = coupled_stacks(crossing, span, mass, damping0, stiffness0,
                                              tyre_loads=True)
    if span.size == steps.size + 1:                              # consecutive steps: views
        now, before = slice(1, None), slice(0, -1)
    else:
        now, before = np.searchsorted(span, steps), np.searchsorted(span, steps - 1)
    ni = load.shape[-1] - 1
    inertia = np.empty((steps.size, n, 2 * n + 1 + 2 * ni))       # M z''_{j-1} on the inputs
    np.negative(stiffness[before], out=inertia[:, :, :n])
    np.negative(damping[before] if damping.ndim == 3 else damping, out=inertia[:, :, n:2 * n])
    inertia[:, :, 2 * n:2 * n + 1 + ni] = load[before]
    inertia[:, :, 2 * n + 1 + ni:] = 0.0
    force = np.zeros((steps.size, n, 1 + 2 * ni))                  # Q_j on [1, g_{j-1}, g_j]
    force[:, :, 0] = load[now, :, 0]
    force[:, :, 1 + ni:] = load[now, :, 1:]
    return newmark.reduced_step_operators(
        newmark_coefficients(crossing), mass,
        damping[now] if damping.ndim == 3 else damping, stiffness[now], force, inertia)


def factor_chunks(crossing: Crossing, first: int = 1):
    """Yields (j0, ``EffectiveFactors`` of steps j0 <= j < j1 stacked) stretch by
    stretch of ``OPERATOR_CHUNK`` steps from j0 = ``first``, every wheel on the
    road (``CondensedSystem.factors``: they do not depend on the road)."""
    system = CondensedSystem(crossing)
    co = newmark_coefficients(crossing)
    for a in range(first, crossing.t.size, OPERATOR_CHUNK):
        steps = np.arange(a, min(a + OPERATOR_CHUNK, crossing.t.size))
        yield a, system.factors(co, crossing.shapes[steps], crossing.slopes[steps])


CONDENSED_FROM = 30
"""A single crossing with more coupled unknowns n = n_dof + N than this is
marched by condensed solves (``march_condensed``: a step costs O(N n_w)), a
smaller one by dense step operators (``operator_chunks`` and ``march``: a step
costs about n^3 to build and (3n)^2 to apply, cheaper below: measured on the
half-car and the eu-5-axle truck, the two cost the same from n ~ 30 to 34)."""


def condensed_march_pays(crossing: Crossing) -> bool:
    """Whether the crossing's linear march is condensed (``CONDENSED_FROM``)."""
    return crossing.vehicle.n_dof + crossing.basis.n_modes > CONDENSED_FROM


def linear_chunks(crossing: Crossing, first: int = 1) -> list:
    """The road-independent linear step data of a crossing from step ``first`` as
    a list: ``factor_chunks`` where ``condensed_march_pays``, else
    ``operator_chunks`` (what ``monolithic.integrate_vbi`` and the unilateral
    solver's linear steps take)."""
    if condensed_march_pays(crossing):
        return list(factor_chunks(crossing, first))
    mass, damping0, stiffness0 = coupled_constant_matrices(crossing)
    return list(operator_chunks(crossing, mass, damping0, stiffness0, first))


def march_condensed(crossing: Crossing, chunks=None) -> np.ndarray:
    """The histories x (n_t, 3, n), x[j] = [z_j, z'_j, z''_j], of the whole
    crossing from rest in static equilibrium, every wheel on the road, one
    condensed solve a step (``CondensedSystem.step``: O(N n_w) a step, no (n, n)
    matrix formed); the same scheme as ``march`` on ``operator_chunks``, to
    round-off. ``chunks``: optionally ``factor_chunks`` of a crossing of the same
    kinematics."""
    system = CondensedSystem(crossing)
    co = newmark_coefficients(crossing)
    vehicle = crossing.vehicle
    g = crossing.road * vehicle.contact_stiffness + crossing.road_rate * vehicle.contact_damping
    x = np.zeros((crossing.t.size, 3, system.nv + system.n_modes))
    x[0, 0], x[0, 2] = initial_displacement_acceleration(crossing, *coupled_constant_matrices(
        crossing))
    for a, factors in (factor_chunks(crossing) if chunks is None else chunks):
        for i in range(factors.schur_inverse.shape[0]):
            system.step(co, factors.at(i), x[a + i - 1], g[a + i], out=x[a + i])
    return x


def wheels_on_span(crossing: Crossing) -> np.ndarray:
    """(n_t,) bool: some wheel couples to the deck at t_j (non-zero mode shapes or
    slopes). The other steps all share one operator."""
    return (np.any(crossing.shapes != 0.0, axis=(1, 2))
            | np.any(crossing.slopes != 0.0, axis=(1, 2)))


def operator_chunks(crossing: Crossing, mass, damping0, stiffness0, first: int = 1):
    """Yields (j0, [T_j for j0 <= j < j1]) stretch by stretch of ``OPERATOR_CHUNK``
    steps, from j0 = ``first`` (>= 1); the steps with no wheel on the span
    reference one shared array."""
    on = wheels_on_span(crossing)
    n_t = crossing.t.size
    shared = None
    for a in range(first, n_t, OPERATOR_CHUNK):
        b = min(a + OPERATOR_CHUNK, n_t)
        steps = np.arange(a, b)
        coupled = steps[on[a:b]]
        if shared is None and coupled.size < steps.size:
            shared = step_operators(crossing, steps[~on[a:b]][:1], mass, damping0,
                                    stiffness0)[0]
        ops = [shared] * steps.size
        if coupled.size:
            for j, t_j in zip(coupled, step_operators(crossing, coupled, mass, damping0,
                                                      stiffness0)):
                ops[j - a] = t_j
        yield a, ops


def march(x: np.ndarray, chunks) -> None:
    """Step x in place: x[j, :3n] = T_j x[j-1]. The rows of x (one per step, then
    optionally a trailing axis of realisations) hold [s_j, 1, r_{j+1}, r'_{j+1}],
    x[0] the start; ``chunks`` as from ``operator_chunks``."""
    dot = np.dot
    for a, ops in chunks:
        ns = ops[0].shape[0]
        b = a + len(ops)
        for t_j, x_prev, x_new in zip(ops, x[a - 1:b - 1], x[a:b, :ns]):
            dot(t_j, x_prev, out=x_new)


def initial_displacement_acceleration(crossing: Crossing, mass, damping0, stiffness0,
                                      load0=None):
    """z_0 and z''_0 of a crossing that starts at rest in static equilibrium on the
    road under the wheels at t = 0: K(0) z_0 = Q(0), z'_0 = 0 (so z''_0 = 0 to
    round-off). Starting at z = 0 instead would start the tyres compressed by the
    road elevation r(x_0) and add a start-up transient. ``load0`` may hold Q(0) for
    several realisations as columns (n, R); the results then are (n, R)."""
    _, stiffness, q0 = coupled_system_at(crossing, 0, mass, damping0, stiffness0)
    load0 = q0 if load0 is None else load0
    z0 = np.linalg.solve(stiffness, load0)
    return z0, np.linalg.solve(mass, load0 - stiffness @ z0)


def initial_state(crossing: Crossing, mass, damping0, stiffness0) -> np.ndarray:
    """s_0 = [z_0, 0, z''_0] (3n,): at rest in static equilibrium on the road at t = 0."""
    n = mass.shape[0]
    s = np.zeros(3 * n)
    s[:n], s[2 * n:] = initial_displacement_acceleration(crossing, mass, damping0,
                                                         stiffness0)
    return s


def state_buffer(crossing: Crossing, road, road_rate, s0) -> np.ndarray:
    """x of ``march`` for the whole crossing: rows [s_j, 1, r_{j+1}, r'_{j+1}]; road
    and road_rate (n_t, n_w) or, for R realisations, (n_t, n_w, R); s0 (3n,) or
    (3n, R)."""
    nw = crossing.vehicle.n_wheels
    ns = 3 * (crossing.vehicle.n_dof + crossing.basis.n_modes)
    extra = np.shape(road)[2:]
    x = np.empty((crossing.t.size, ns + 1 + road_inputs(crossing)) + extra)
    x[:, ns] = 1.0
    x[:-1, ns + 1:ns + 1 + nw] = road[1:]
    if road_inputs(crossing) > nw:
        x[:-1, ns + 1 + nw:] = road_rate[1:]
    x[-1, ns + 1:] = 0.0
    x[0, :ns] = s0 if np.ndim(s0) == 1 + len(extra) else np.reshape(s0, (ns,) + (1,) * len(extra))
    return x
