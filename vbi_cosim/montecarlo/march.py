"""Marching a group of realisations with the shared operators of ``batch_operators``.

Each column of the state is one realisation (one road profile); the road under the
wheels is interpolated with ``road.interpolate`` (the formula of
``RoadProfile.elevation``, bit for bit). Two marches:

- ``march_states``: the full Newmark state of every step (for full results);
- ``march_outputs``: the displacement-velocity state by the phases of
  ``BatchOperators.plan``, keeping only the outputs (midspan deflection, deflection
  under each wheel, contact forces, load effects) and their extrema, window by
  window of about ``WINDOW`` steps (no (n_t, ., R) array but the one asked for).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .operators import BatchOperators
from ..core.crossing import check_profile_covers
from ..core.coupled import initial_displacement_acceleration, march, state_buffer
from ..core.road import RoadProfile, interpolate

__all__ = ["WINDOW", "WINDOW_BYTES", "Extrema", "MarchOutputs", "RoadInputs", "initial_states",
           "march_outputs", "march_states", "road_under_wheels"]

WINDOW = 128
"""Most steps marched between two reductions of the outputs."""
WINDOW_BYTES = 1 << 23
"""Largest window of a march (fewer steps for wide groups; measured: 8 MB marched
the continuous-3 case ~10% faster than 2 MB with one block of 256 realisations,
the eu-5-axle case alike)."""


def _on_one_grid(profiles: list[RoadProfile]) -> bool:
    first = profiles[0]
    return all(p.period == first.period and p.x.shape == first.x.shape
               and (p.x is first.x or np.array_equal(p.x, first.x)) for p in profiles)


def _stacked_samples(profiles: list[RoadProfile]) -> np.ndarray:
    """The samples of profiles on one grid, (n + 1, R) on the extended grid."""
    return profiles[0].grid.extend(np.stack([p.elevation_samples for p in profiles],
                                            axis=-1))


def _lane_wheels(operators: BatchOperators, lanes: dict) -> list:
    """[(wheel indices, that lane's profiles)] of the lanes the wheels use; a list
    of profiles is lane 0's. Raises ValueError if a wheel's lane has none."""
    if not isinstance(lanes, dict):
        lanes = {0: lanes}
    lane_of = operators.crossing.wheel_lanes
    missing = sorted(set(int(k) for k in lane_of) - set(lanes))
    if missing:
        raise ValueError(f"road profiles: none given for lane(s) {missing}")
    out = []
    for lane, profiles in lanes.items():
        wheels = np.flatnonzero(lane_of == lane)
        if wheels.size:
            out.append((wheels, list(profiles)))
    return out


def road_under_wheels(operators: BatchOperators, lanes: dict):
    """(road, rate), each (n_t, n_w, R): the elevation r [m] and its time rate
    (dir v) dr/dx [m/s] under the wheels, each from its lane's profile, for each
    realisation, as ``crossing.crossing`` computes them. ``lanes``: {lane: [one
    RoadProfile per realisation]}. Raises ValueError if a profile does not cover
    its wheels' travel."""
    crossing = operators.crossing
    lanes_used = _lane_wheels(operators, lanes)
    count = len(lanes_used[0][1])
    road = np.empty(crossing.positions.shape + (count,))
    slope = np.empty_like(road)
    for wheels, profiles in lanes_used:
        x = crossing.positions[:, wheels]
        for p in profiles:
            check_profile_covers(p, x)
        if _on_one_grid(profiles):
            road[:, wheels], slope[:, wheels] = interpolate(_stacked_samples(profiles),
                                                            profiles[0].grid.locate(x))
        else:
            road[:, wheels] = np.stack([p.elevation(x) for p in profiles], axis=-1)
            slope[:, wheels] = np.stack([p.slope(x) for p in profiles], axis=-1)
    return road, crossing.wheel_speed[:, None] * slope


class _LaneRoad:
    """The road under the wheels of one lane: samples on one grid, or the whole
    (road, slope) of profiles on their own grids."""

    def __init__(self, crossing, wheels: np.ndarray, profiles: list[RoadProfile]):
        self.wheels, self.count = wheels, len(profiles)
        x = crossing.positions[:, wheels]
        for p in profiles:
            check_profile_covers(p, x)
        self.whole = None
        if _on_one_grid(profiles):
            self.samples = _stacked_samples(profiles)
            self.points = profiles[0].grid.locate(x)
        else:
            self.whole = (np.stack([p.elevation(x) for p in profiles], axis=-1),
                          np.stack([p.slope(x) for p in profiles], axis=-1))

    def road_and_slope(self, a: int, b: int):
        if self.whole is not None:
            return self.whole[0][a:b], self.whole[1][a:b]
        return interpolate(self.samples, self.points.rows(a, b))


class RoadInputs:
    """The road's load on the tyres g_j = k r_j + c r'_j [N] under the wheels of a
    group of realisations (``BatchOperators``'s inputs), each wheel on its lane's
    profile, step range by step range; g_j = 0 for j >= n_t. ``lanes``: {lane:
    [one RoadProfile per realisation]}. Raises ValueError if a profile does not
    cover its wheels' travel."""

    def __init__(self, operators: BatchOperators, lanes: dict):
        crossing = operators.crossing
        vehicle = crossing.vehicle
        self.n_t, self.n_wheels = crossing.t.size, vehicle.n_wheels
        self.kt = vehicle.contact_stiffness[:, None]
        self.rate = bool(np.any(vehicle.contact_damping))
        self.ct_speed = (vehicle.contact_damping * crossing.wheel_speed)[:, None]
        self.lanes = [_LaneRoad(crossing, w, p) for w, p in _lane_wheels(operators, lanes)]
        self.count = self.lanes[0].count
        self.one_lane = len(self.lanes) == 1

    def rows(self, a: int, b: int) -> np.ndarray:
        """(b - a, n_w, R): g_a .. g_{b-1} [N]."""
        end = min(b, self.n_t)
        out = np.zeros((b - a, self.n_wheels, self.count))
        if end <= a:
            return out
        if self.one_lane:
            road, slope = self.lanes[0].road_and_slope(a, end)
        else:
            road, slope = (np.empty((end - a, self.n_wheels, self.count)) for _ in range(2))
            for lane in self.lanes:
                road[:, lane.wheels], slope[:, lane.wheels] = lane.road_and_slope(a, end)
        np.multiply(self.kt, road, out=out[:end - a])
        if self.rate:
            out[:end - a] += self.ct_speed * slope
        return out


def initial_states(operators: BatchOperators, contact: np.ndarray) -> np.ndarray:
    """s_0 per realisation (3n, R): at rest in static equilibrium on its road at
    t = 0 (``coupled.initial_displacement_acceleration``); contact (n_w, R) the
    road's load on the tyres at t = 0, k r + c r' [N] (``RoadInputs``)."""
    crossing, n = operators.crossing, operators.n
    vehicle = crossing.vehicle
    nv, d = vehicle.n_dof, vehicle.contact_dof
    load = np.zeros((n, contact.shape[1]))
    load[d] += contact
    load[nv:] -= crossing.shapes[0].T @ (vehicle.static_loads[:, None] + contact)
    s0 = np.zeros((3 * n, contact.shape[1]))
    s0[:n], s0[2 * n:] = initial_displacement_acceleration(
        crossing, operators.mass, operators.damping0, operators.stiffness0, load)
    return s0


def march_states(operators: BatchOperators, road: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """The ``coupled.march`` buffer of a group: (n_t, 3n + 1 + n_i, R), rows
    [s_j, 1, u_{j+1}], from road and rate (n_t, n_w, R)."""
    vehicle = operators.crossing.vehicle
    contact = vehicle.contact_stiffness[:, None] * road[0] \
        + vehicle.contact_damping[:, None] * rate[0]
    x = state_buffer(operators.crossing, road, rate, initial_states(operators, contact))
    march(x, operators.chunks())
    return x


class Extrema(NamedTuple):
    """Extrema of a group over the whole crossing, per realisation (R,)."""

    deflection_min: np.ndarray
    """(1 + n_w, R) minimum of [midspan w, w under each wheel] [m, up +]."""
    force_max: np.ndarray
    """(n_w, R) largest contact force [N]."""
    force_min: np.ndarray
    """(n_w, R) smallest contact force [N]."""
    effect_max: np.ndarray
    """(n_effects, R) largest value of each load effect (``effect_names``) [SI]."""
    effect_min: np.ndarray
    """(n_effects, R) smallest value of each load effect [SI]."""
    lift_offs: np.ndarray
    """(R,) int: times a contact force went from >= 0 to < 0, over all wheels."""


class MarchOutputs(NamedTuple):
    """What ``march_outputs`` returns."""

    extrema: Extrema | None
    """None when every series was kept."""
    series: np.ndarray | None
    """(n_t, n_out, k): [midspan w, w under each wheel, contact forces, load
    effects] of the first k realisations kept [m, m, N, SI]; None if k = 0."""


class _OutputMarch:
    """One group on the displacement-velocity state (see ``march_outputs``).

    The R realisations are held as column blocks of at most ``MarchPlan.group``
    (padded with zero roads): arrays (blocks, rows, width), each block
    contiguous. Every product is applied to all blocks before the next one (one
    matmul call), so an operator is read from memory once per group; with
    several worker threads each product stays below the size at which BLAS
    threads it (one block for one thread)."""

    def __init__(self, operators: BatchOperators, lanes: dict, keep: int | None,
                 workers: int):
        self.ops = operators
        self.nw, self.ni, self.n_out = operators.n_wheels, operators.n_inputs, operators.n_out
        self.ne = operators.n_effects
        self.roads = RoadInputs(operators, lanes)
        self.count, self.n_t = self.roads.count, operators.crossing.t.size
        self.plan = operators.plan(workers)
        self.blocks = -(-self.count // self.plan.group)
        self.width = -(-self.count // self.blocks)
        self.every_series = keep is None
        kept = self.count if self.every_series else keep
        self.y = np.empty((self.n_t, self.n_out, kept)) if kept else None
        shape = (self.blocks, 1, self.width)
        self.deflection_min = np.full((self.blocks, 1 + self.nw, self.width), np.inf)
        self.force_max = np.full((self.blocks, self.nw, self.width), -np.inf)
        self.force_min = np.full((self.blocks, self.nw, self.width), np.inf)
        self.effect_max = np.full((self.blocks, self.ne, self.width), -np.inf)
        self.effect_min = np.full((self.blocks, self.ne, self.width), np.inf)
        self.negative = np.zeros((self.blocks, self.nw, self.width), dtype=bool)
        self.lift_offs = np.zeros(shape, dtype=int)

    def to_blocks(self, a: np.ndarray) -> np.ndarray:
        """(..., rows, R) -> (..., blocks, rows, width), zero-padded (a copy)."""
        lead, w = a.shape[:-1], self.width
        out = np.empty(lead[:-1] + (self.blocks, lead[-1], w))
        for c in range(self.blocks):                        # one copy, block by block
            part = a[..., c * w:(c + 1) * w]
            out[..., c, :, :part.shape[-1]] = part
            out[..., c, :, part.shape[-1]:] = 0.0
        return out

    def from_blocks(self, a: np.ndarray) -> np.ndarray:
        """(..., blocks, rows, width) -> (..., rows, R)."""
        b = np.moveaxis(a, -3, -2)
        return b.reshape(b.shape[:-2] + (-1,))[..., :self.count]

    def inputs(self, a: int, b: int) -> np.ndarray:
        """(b - a, blocks, n_w, width): g_a .. g_{b-1} in blocks."""
        return self.to_blocks(self.roads.rows(a, b))

    def collect(self, a: int, b: int, ys: np.ndarray, forces_only: bool) -> None:
        """Outputs of steps a-1 .. b-2: ys (k, blocks, p, n_o, width) their rows,
        k p = b - a steps (only the contact forces if ``forces_only``: the
        approach, the deck at rest, so every deflection and effect is 0)."""
        nw, y = self.nw, self.y
        f = ys if forces_only else ys[..., 1 + nw:1 + 2 * nw, :]
        if y is not None:
            k = y.shape[-1]
            rows = np.moveaxis(ys, 1, 3)                  # (k, p, n_o, blocks, width)
            rows = rows.reshape(rows.shape[:3] + (-1,))[..., :k].reshape((b - a,) + rows.shape[2:3] + (k,))
            if forces_only:
                y[a - 1:b - 1] = 0.0
                y[a - 1:b - 1, 1 + nw:1 + 2 * nw] = rows
            else:
                y[a - 1:b - 1] = rows
        if self.every_series:
            return
        steps = (0, 2)
        np.maximum(self.force_max, f.max(axis=steps), out=self.force_max)
        np.minimum(self.force_min, f.min(axis=steps), out=self.force_min)
        self.count_lift_offs(f)
        if forces_only:
            np.minimum(self.deflection_min, 0.0, out=self.deflection_min)
            np.maximum(self.effect_max, 0.0, out=self.effect_max)
            np.minimum(self.effect_min, 0.0, out=self.effect_min)
            return
        np.minimum(self.deflection_min, ys[..., :1 + nw, :].min(axis=steps),
                   out=self.deflection_min)
        if self.ne:
            e = ys[..., 1 + 2 * nw:, :]
            np.maximum(self.effect_max, e.max(axis=steps), out=self.effect_max)
            np.minimum(self.effect_min, e.min(axis=steps), out=self.effect_min)

    def count_lift_offs(self, f: np.ndarray) -> None:
        """Add the steps of f (k, blocks, p, n_w, width) at which a force goes
        negative."""
        negative = f < 0.0
        if negative.any() or self.negative.any():
            neg = np.moveaxis(negative, 1, 2)                # (k, p, blocks, n_w, width)
            neg = neg.reshape((-1,) + neg.shape[2:])
            starts = neg.copy()
            starts[0] &= ~self.negative
            starts[1:] &= ~neg[:-1]
            self.lift_offs += starts.sum(axis=(0, 2))[:, None]
        self.negative = negative[-1, :, -1]

    def run_phase(self, phase, s_in: np.ndarray) -> np.ndarray:
        """The steps of one phase from the state s_in (blocks, m, width) before its
        first step; returns the state after them. Window rows per block [y of the
        previous product (p n_o), s, 1, g_{b-1} .. g_{b+p-1}] (b the product's
        first step)."""
        a, p, ops, forces_only = phase
        nb, nc, w, ni = len(ops), self.blocks, self.width, self.ni
        if nb == 0:
            return s_in
        n_o, m = (self.nw, s_in.shape[1]) if forces_only else (self.n_out, 2 * self.ops.n)
        ny = p * n_o
        ui = ny + m + 1
        rows = ui + (p + 1) * ni
        per_window = max(1, min(WINDOW // p, WINDOW_BYTES // (8 * nc * rows * w) - 1))
        win = np.empty((min(per_window, nb) + 1, nc, rows, w))
        win[0, :, ny:ny + m] = s_in
        win[:, :, ny + m] = 1.0
        win[0, :, ui:] = np.moveaxis(self.inputs(a - 1, a + p), 0, 1).reshape(nc, -1, w)
        matmul = np.matmul
        for b0 in range(0, nb, per_window):
            k = min(per_window, nb - b0)
            start = a + b0 * p                              # first step of the window
            u = self.inputs(start + p - 1, start + (k + 1) * p)
            for t in range(p + 1):                          # g of step b + t - 1 of each product
                win[1:k + 1, :, ui + t * ni:ui + (t + 1) * ni] = u[t:t + p * k:p]
            for op, x_prev, x_new in zip(ops[b0:b0 + k], win[:k], win[1:k + 1]):
                matmul(op, x_prev[:, ny:], out=x_new[:, :ny + m])  # every block
            ys = win[1:k + 1, :, :ny].reshape(k, nc, p, n_o, w)
            self.collect(start, start + k * p, ys, forces_only)
            win[0] = win[k]
        return win[0, :, ny:ny + m].copy()

    def finish(self, s: np.ndarray) -> MarchOutputs:
        """The outputs of the last step (no step follows it) from its state s
        (blocks, 2n, width)."""
        n, ni = self.ops.n, self.ni
        last = self.n_t - 1
        cols = np.r_[0:2 * n, 3 * n:3 * n + 1 + ni]
        x = np.concatenate([s, np.ones((self.blocks, 1, self.width)),
                            self.inputs(last, self.n_t)[0]], axis=1)
        y_last = self.ops.output_operators([last])[0][:, cols] @ x     # (blocks, n_o, w)
        self.collect(last + 1, last + 2, y_last[None, :, None], False)
        if self.every_series:
            return MarchOutputs(None, self.y)
        lift_offs = self.from_blocks(self.lift_offs)[0]
        return MarchOutputs(Extrema(*(self.from_blocks(e) for e in (
            self.deflection_min, self.force_max, self.force_min, self.effect_max,
            self.effect_min)), lift_offs), self.y)

    def run(self) -> MarchOutputs:
        ns = 2 * self.ops.n
        s0 = self.to_blocks(initial_states(self.ops, self.roads.rows(0, 1)[0])[:ns])
        s = s0
        if self.plan.first_coupled > 1:                     # approach: vehicle rows only
            vi = self.ops.vehicle_rows()
            sv = s0[:, vi]
            for phase in self.plan.approach:
                sv = self.run_phase(phase, sv)
            s = np.zeros_like(s0)
            s[:, vi] = sv
        for phase in self.plan.coupled:
            s = self.run_phase(phase, s)
        return self.finish(s)


def march_outputs(operators: BatchOperators, lanes, keep: int | None = None,
                  workers: int = 1) -> MarchOutputs:
    """March one group on the displacement-velocity state (``BatchOperators.plan``).

    ``lanes``: {lane: [one RoadProfile per realisation]} (a list: lane 0's).
    ``keep=None``: the series of every realisation, no extrema. ``keep=k``: the
    extrema over the whole crossing and the series of the first k realisations.
    Raises ValueError if a profile does not cover its wheels' travel or a wheel's
    lane has no profiles."""
    return _OutputMarch(operators, lanes, keep, workers).run()
