"""Step operators shared by the realisations of a batch (``montecarlo``).

All roughness realisations of a speed share the time grid, the wheel positions and
so the time-varying coupled matrices; the road enters only the load. The operators
of ``coupled`` are therefore built once per kinematics (``BatchOperators``) and
applied to matrices whose columns are the realisations.

Two forms:

- the full Newmark state s = [z, z', z''] (``coupled.operator_chunks``), for full
  results;
- the displacement-velocity state with output rows stacked on top (``reduced``):
  A_j = [[O'_{j-1}], [T'_j]] with [y_{j-1}, z_j, z'_j] = A_j [z_{j-1}, z'_{j-1}, 1,
  u_{j-1}, u_j], y the outputs (midspan deflection, deflection under each wheel,
  contact forces, load effects) and u_j the road's load on the tyres, g_i = k_i r_i
  + c_i r'_i per wheel (the road enters the equations only so, docs/physics.md,
  section 5). ``plan`` groups them into products of several steps composed
  beforehand.

The load effects (``load_effects``) are linear in the state and the road: with
the contact forces F_j = O^F_j [s_j, 1, u_j], the mode-acceleration form
E_j = G(x_j) F_j + E_n (q_j - p_j / omega^2), p_j = -Phi(x_j)^T F_j, is

    E_j = H_j O^F_j [s_j, 1, u_j] + E_n q_j,   H_j = G(x_j) + E_n Omega^-2 Phi(x_j)^T

(G the static influence at the wheel positions, shared by all realisations), so
each is one more output row of the step operator: no extra product per step.
"""
from __future__ import annotations

import dataclasses
from concurrent.futures import ThreadPoolExecutor
from typing import NamedTuple

import numpy as np

from ..core.crossing import Crossing
from ..core.coupled import (coupled_constant_matrices, linear_chunks, operator_chunks,
                            reduced_step_operators, wheels_on_span)
from ..core.load_effects import LoadEffects, load_effects

__all__ = ["BLOCK", "BLOCK_APPROACH", "BUILD_CHUNK", "GROUP", "MIN_GROUP", "MNK_SAFE", "BatchOperators",
           "MarchPlan", "Phase", "block_shape", "compose", "crossing_effects",
           "default_workers", "operators_for"]

BLOCK = 16
"""At most this many coupled steps per product of a ``plan`` (composed beforehand:
for the Teesta case a (8*9+28) x 47 product does 8 steps with ~30% of the
arithmetic of 8 single (9+28) x 33 steps, and an eighth of the calls)."""
BLOCK_APPROACH = 16
"""At most this many approach steps (vehicle rows only) per product."""
GROUP = 256
"""Largest group of realisations marched together (and largest column block)."""
MIN_GROUP = 32
"""Smallest group a block size may impose (narrower products waste the calls)."""
BUILD_CHUNK = 64
"""Steps whose operators are built and composed together (a few MB: the build
stays in cache; measured ~2x faster than 512 for 30 modes)."""
MNK_SAFE = 500_000
"""With several worker threads, products stay below this m*n*k: OpenBLAS threads
larger products, and threaded products inside the worker threads oversubscribe
the cores (measured: ~60 GFLOP/s
below, 2-6 above on 2 cores; scipy-openblas 0.3.31 threads a dgemm from m*n*k ~
520 000 on: 204 x 87 x 32 took 1.4 x the time of one thread)."""


def default_workers() -> int:
    """Threads stepping groups in parallel by default: 1. The products are BLAS
    calls, and OpenBLAS (as numpy ships it) serialises calls from several threads
    (measured on 2 cores: two threads each stepping 204 x 87 x 26 products did
    0.9 x the work of one in the same time); one thread with wide products (which
    OpenBLAS may thread itself) was as fast or faster on every bench case, at half
    the CPU time. Processes (the study's executors) do run in parallel."""
    return 1


def block_shape(most: int, n_out: int, m: int, n_in: int,
                width: int | None = None, limit: int | None = MNK_SAFE) -> tuple[int, int]:
    """(p, group): the steps per product, a power of two up to ``most``, with the
    least arithmetic per step, (p n_out + m) (m + 1 + (p + 1) n_in) / p, among
    those whose product with ``group`` realisations stays below ``limit`` (m*n*k;
    None: no limit) for a group of at least ``MIN_GROUP`` (or the given
    ``width``); group the widest such group, at most ``GROUP``."""
    best = None
    p = 1
    while p <= most:
        size = (p * n_out + m) * (m + 1 + (p + 1) * n_in)
        fits = GROUP if limit is None else limit // size
        if p == 1 or fits >= (MIN_GROUP if width is None else width):
            if best is None or size / p < best[0]:
                best = (size / p, p, max(1, min(GROUP, fits)))
        p *= 2
    return best[1], best[2]


def compose(ops: np.ndarray, n_out: int, m: int, n_in: int) -> np.ndarray:
    """Products of p consecutive steps. ops (n_b, p, n_out + m, m + 1 + 2 n_in), each
    [y_{j-1}, s_j] = A_j [s_{j-1}, 1, u_{j-1}, u_j]; returns B (n_b, p n_out + m,
    m + 1 + (p + 1) n_in) with [y_{a-1}, .., y_{a+p-2}, s_{a+p-1}] = B [s_{a-1}, 1,
    u_{a-1}, .., u_{a+p-1}] (the same linear map; round-off apart)."""
    nb, p = ops.shape[:2]
    if p == 1:
        return ops[:, 0]
    w = m + 1 + (p + 1) * n_in
    out = np.zeros((nb, p * n_out + m, w))
    e = np.zeros((nb, m + 1, w))                          # [s, 1] in the block's inputs
    e[:, m, m] = 1.0
    for i in range(p):
        a = ops[:, i]
        used = m + 1 + (i + 1) * n_in                       # e reads no later input
        r = np.zeros((nb, a.shape[1], used + n_in))
        if i == 0:                                          # e = [I, 0]: exactly a
            r[:, :, :m + 1] = a[:, :, :m + 1]
        else:
            np.matmul(a[:, :, :m + 1], e[:, :, :used], out=r[:, :, :used])
        r[:, :, used - n_in:] += a[:, :, m + 1:]
        out[:, i * n_out:(i + 1) * n_out, :used + n_in] = r[:, :n_out]
        e[:, :m, :used + n_in] = r[:, n_out:]
    out[:, p * n_out:] = e[:, :m]
    return out


class Phase(NamedTuple):
    """A stretch of a march: ``products`` applied one after the other from step
    ``start``, each doing ``steps`` steps; ``vehicle_only``: the approach, on the
    vehicle rows and columns alone (no wheel on the span, the deck at rest)."""

    start: int
    steps: int
    products: list
    vehicle_only: bool


class MarchPlan(NamedTuple):
    """The phases of a march; ``first_coupled``: the first step after the
    vehicle-only approach (1 when there is none); ``group``: the realisations per
    product that keep every product below ``MNK_SAFE``."""

    first_coupled: int
    phases: list[Phase]
    group: int

    @property
    def approach(self) -> list[Phase]:
        return [p for p in self.phases if p.vehicle_only]

    @property
    def coupled(self) -> list[Phase]:
        return [p for p in self.phases if not p.vehicle_only]


def crossing_effects(crossing: Crossing) -> tuple[LoadEffects | None, bool]:
    """(the load effects of the crossing's bridge and basis, corrected): the
    mode-acceleration form where the bridge has a static flexibility (beam
    bridges), the plain modal sum for imported modes (as
    ``load_effects.crossing_load_effects``); (None, False) for a bridge without
    output points on its mesh (a single span of an odd number of elements)."""
    try:
        effects = load_effects(crossing.scenario.bridge, crossing.basis)
    except ValueError:
        return None, False
    return effects, effects.adjoint is not None


class BatchOperators:
    """The road-independent part of a batch, built from one crossing: the constant
    coupled matrices, the step operators (built on first use, then kept) and the
    output operators. Serves every crossing of the same kinematics
    (``same_kinematics``). Building is not thread-safe: call ``chunks`` or ``plan``
    once before threads share the object; afterwards it is only read."""

    def __init__(self, crossing: Crossing):
        self.crossing = crossing
        self.mass, self.damping0, self.stiffness0 = coupled_constant_matrices(crossing)
        self.n = self.mass.shape[0]
        vehicle = crossing.vehicle
        self.n_vehicle, self.n_wheels = vehicle.n_dof, vehicle.n_wheels
        self.n_inputs = self.n_wheels               # g = k r + c r' per wheel
        self.effects, self.corrected = crossing_effects(crossing)
        self.effect_names = () if self.effects is None else \
            tuple(f"{p}_{e}" for p, e in self.effects.keys)
        self.n_effects = len(self.effect_names)
        self.n_out = 1 + 2 * self.n_wheels + self.n_effects
        self._chunks = None
        self._linear = None
        self._plan = None

    def same_kinematics(self, crossing: Crossing) -> bool:
        """Whether ``crossing`` has this time grid, these wheel positions and mode
        shapes (so these operators)."""
        a = self.crossing
        return (a.t.size == crossing.t.size and np.array_equal(a.t, crossing.t)
                and np.array_equal(a.positions, crossing.positions)
                and np.array_equal(a.shapes, crossing.shapes)
                and np.array_equal(a.slopes, crossing.slopes))

    def chunks(self) -> list:
        """``coupled.operator_chunks`` of the full state, built once."""
        if self._chunks is None:
            self._chunks = list(operator_chunks(self.crossing, self.mass, self.damping0,
                                                self.stiffness0))
        return self._chunks

    def linear_chunks(self) -> list:
        """``coupled.linear_chunks`` (what a single linear or unilateral run's
        steps take), built once."""
        if self._linear is None:
            self._linear = linear_chunks(self.crossing)
        return self._linear

    def output_operators(self, steps) -> np.ndarray:
        """O_j (len(steps), n_out, 3n + 1 + n_w): y_j = O_j [s_j, 1, g_j] with y =
        [midspan w, w under each wheel, contact forces, load effects] [m, m, N, SI]
        (midspan at ``Bridge.reference_midspan``; effects as ``effect_names``)."""
        kinematics, n = self.crossing, self.n
        vehicle = kinematics.vehicle
        nv, nw, ni = self.n_vehicle, self.n_wheels, self.n_inputs
        kt, ct, d = vehicle.contact_stiffness, vehicle.contact_damping, vehicle.contact_dof
        speed = kinematics.wheel_speed                     # (n_w,) signed
        steps = np.asarray(steps)
        phi, dphi = kinematics.shapes[steps], kinematics.slopes[steps]
        o = np.zeros((steps.size, self.n_out, 3 * n + 1 + ni))
        o[:, 0, nv:n] = kinematics.basis.shapes(
            np.array([kinematics.scenario.bridge.reference_midspan]))[0]
        o[:, 1:1 + nw, nv:n] = phi
        f = o[:, 1 + nw:1 + 2 * nw]
        f[..., nv:n] = kt[:, None] * phi + (ct * speed)[:, None] * dphi
        f[..., n + nv:2 * n] = ct[:, None] * phi
        for i in range(nw):
            f[:, i, d[i]] -= kt[i]
            f[:, i, n + d[i]] -= ct[i]
            f[:, i, 3 * n + 1 + i] = 1.0                       # g_i = k r_i + c r'_i
        f[..., 3 * n] = vehicle.static_loads
        if self.effects is not None:
            e = o[:, 1 + 2 * nw:]
            if self.corrected:
                e[...] = self.effect_influence(steps) @ f
            e[..., nv:n] += self.effects.modal
        return o

    def effect_influence(self, steps) -> np.ndarray:
        """H_j (len(steps), n_effects, n_w): E_j = H_j F_j + E_n q_j, the effects of
        unit contact forces at the wheel positions of step j (static influence G
        less the part the modes carry, E_n Omega^-2 Phi^T)."""
        effects, kinematics = self.effects, self.crossing
        g = effects.influence(kinematics.positions[steps]).transpose(0, 2, 1)
        phi_t = kinematics.shapes[steps].transpose(0, 2, 1)          # (., N, n_w)
        return g + (effects.modal / kinematics.basis.omega**2) @ phi_t

    def _reduced_with_outputs(self, steps: np.ndarray) -> np.ndarray:
        """A_j of the given steps, stacked (len(steps), n_out + 2n, 2n + 1 + 2 n_w):

            [y_{j-1}, z_j, z'_j] = A_j [z_{j-1}, z'_{j-1}, 1, g_{j-1}, g_j],
            A_j = [[O'_{j-1}], [T'_j]],

        T'_j of ``coupled.reduced_step_operators`` (the acceleration folded in,
        on the tyre loads g) and O'_{j-1} the output rows (they never read the
        acceleration)."""
        n, n_out, nw = self.n, self.n_out, self.n_wheels
        out = np.empty((steps.size, n_out + 2 * n, 2 * n + 1 + 2 * nw))
        o = self.output_operators(steps - 1)                # [z, z', z'', 1, g]: no z''
        out[:, :n_out, :2 * n] = o[:, :, :2 * n]
        out[:, :n_out, 2 * n:2 * n + 1 + nw] = o[:, :, 3 * n:]
        out[:, :n_out, 2 * n + 1 + nw:] = 0.0
        out[:, n_out:] = reduced_step_operators(self.crossing, steps, self.mass,
                                                self.damping0, self.stiffness0)
        return out

    def plan(self, workers: int = 1) -> MarchPlan:
        """The march of ``batch_march.march_outputs`` as phases: the approach (the
        vehicle-only block of one shared operator) and the coupled steps, in
        products of p steps composed beforehand (``compose``: fewer, larger
        products; the intermediate states are never formed, only the outputs; p
        from ``block_shape``), then the remaining steps one by one. Built once,
        stretch by stretch (no table of every step's operator is kept)."""
        if self._plan is None:
            self._plan = self._build_plan(workers)
        return self._plan

    def _build_plan(self, workers: int) -> MarchPlan:
        n_t = self.crossing.t.size
        ns, ni, n_out = 2 * self.n, self.n_inputs, self.n_out
        on = wheels_on_span(self.crossing)
        if self.effects is not None:
            # a wheel on a support (say a fixed end: no shape, no slope) still loads
            # its reaction: the approach ends when a wheel reaches the deck
            x = self.crossing.positions
            on = on | np.any((x >= 0.0) & (x <= self.crossing.scenario.bridge.span), axis=1)
        coupled = np.flatnonzero(on)
        first = int(coupled[0]) if coupled.size else n_t
        limit = MNK_SAFE if workers > 1 else None          # one thread: BLAS may thread
        p, group = block_shape(BLOCK, n_out, ns, ni, limit=limit)
        phases = []
        if on[0] or first < 2:
            first = 1
        else:
            shared = self._reduced_with_outputs(np.array([1]))[0]
            phases.extend(self._approach_phases(shared, first, group, limit))
        nb = (n_t - first) // p
        per_piece = max(1, BUILD_CHUNK // p)
        pieces = [first + np.arange(a * p, min(a + per_piece, nb) * p)
                  for a in range(0, nb, per_piece)]

        def build(steps):
            ops = self._reduced_with_outputs(steps)
            return compose(ops.reshape((-1, p) + ops.shape[1:]), n_out, ns, ni)

        if workers > 1 and len(pieces) > 1:
            with ThreadPoolExecutor(workers) as pool:
                built = list(pool.map(build, pieces))
        else:
            built = [build(q) for q in pieces]
        if built:
            phases.append(Phase(first, p, [b for part in built for b in part], False))
        rest = np.arange(first + nb * p, n_t)
        singles = list(self._reduced_with_outputs(rest)) if rest.size else []
        phases.append(Phase(first + nb * p, 1, singles, False))
        return MarchPlan(first, phases, group)

    def vehicle_rows(self) -> np.ndarray:
        """Indices of the vehicle displacements and velocities in [z, z']."""
        return np.r_[0:self.n_vehicle, self.n:self.n + self.n_vehicle]

    def _approach_phases(self, shared: np.ndarray, first: int, group: int,
                         limit: int | None) -> list[Phase]:
        """Steps 1 .. first - 1: the deck is exactly at rest, so only the vehicle
        rows and columns of the shared operator act (the same numbers); products
        for groups of ``group`` realisations."""
        n_out, ns, nw, ni = self.n_out, 2 * self.n, self.n_wheels, self.n_inputs
        vi = self.vehicle_rows()
        rows = np.concatenate([np.arange(1 + nw, 1 + 2 * nw), n_out + vi])   # forces
        cols = np.concatenate([vi, ns + np.arange(1 + 2 * ni)])
        op = np.ascontiguousarray(shared[np.ix_(rows, cols)])
        p, _ = block_shape(BLOCK_APPROACH, nw, vi.size, ni, width=group, limit=limit)
        nb = (first - 1) // p
        phases = []
        if nb:
            block = compose(np.broadcast_to(op, (1, p) + op.shape), nw, vi.size, ni)[0]
            phases.append(Phase(1, p, [block] * nb, True))
        phases.append(Phase(1 + nb * p, 1, [op] * (first - 1 - nb * p), True))
        return phases


def _kinematics_key(crossing: Crossing) -> str:
    """What the step operators depend on: the scenario less the road's class and seed."""
    s = crossing.scenario
    return repr(dataclasses.replace(s, road=dataclasses.replace(s.road, road_class="none",
                                                                seed=0)))


def operators_for(crossing: Crossing, share: dict | None) -> BatchOperators:
    """The operators of ``crossing``: those of an earlier crossing kept in ``share``
    (a dict the caller keeps across calls) if it has the same kinematics (checked:
    time grid, wheel positions, mode shapes), else new ones (then kept there)."""
    if share is None:
        return BatchOperators(crossing)
    key = _kinematics_key(crossing)
    known = share.get(key)
    if known is not None and known.same_kinematics(crossing):
        return known
    operators = BatchOperators(crossing)
    share[key] = operators
    return operators
