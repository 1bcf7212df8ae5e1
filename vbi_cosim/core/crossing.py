"""Kinematics of a crossing: time grid, wheel positions and what the wheels see.

One vehicle: the front axle starts at x = -approach (on the road before the left
support) and moves at constant speed v; wheel i is ``axle_offset[i]`` behind it.
Several vehicles (``Scenario.vehicles``): wheel i of vehicle v is at

    x_i(t) = start_v + dir_v (v_v t - offset_i),

it runs over the profile of its vehicle's lane (``road.lane_road``) and the road
under it changes at the rate r' = dir_v v_v dr/dx (``Crossing.wheel_speed`` is the
signed speed dir_v v_v of each wheel). The run ends when the last axle of every
vehicle has left the deck, plus ``extra_time``. Time is t_n = n dt from the integer
step count n.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .grillage import on_wheel_lanes
from .modal import ModalBasis, modal_basis
from .params import Scenario, travel_distance
from .road import RoadProfile, lane_road, road_profile
from .vehicle import VehicleModel, combine, vehicle_model

__all__ = ["Crossing", "WheelKinematics", "check_newmark_stability", "check_profile_covers",
           "crossing", "front_axle_start", "lane_profiles", "omega_bound", "step_count",
           "traffic_model", "wheel_kinematics", "wheel_positions"]


def step_count(scenario: Scenario) -> int:
    """Number of time steps until the last axle of every vehicle has left the deck
    (+ extra time): the longest travel_distance / speed of ``Scenario.vehicles``."""
    span = scenario.bridge.span
    duration = max(travel_distance(tv, span) / tv.speed for tv in scenario.vehicles) \
        + scenario.run.extra_time
    return int(math.ceil(duration / scenario.run.time_step - 1e-9))


def front_axle_start(scenario: Scenario) -> float:
    """Initial front-axle position [m] of the (first) vehicle (x = 0 at the left
    support): -approach without traffic."""
    return scenario.vehicles[0].start


def traffic_model(scenario: Scenario) -> tuple[VehicleModel, tuple, tuple]:
    """(model, vehicle_dofs, vehicle_wheels) of the scenario's vehicles: the
    combined block-diagonal ``VehicleModel`` (``vehicle.combine``; wheel and DOF
    names unchanged for one vehicle, prefixed ``v1_``, ``v2_`` .. for several) and,
    per vehicle, the slice of its DOFs and of its wheels in the combined model."""
    models = [vehicle_model(tv.vehicle) for tv in scenario.vehicles]
    prefixes = ("",) if len(models) == 1 else tuple(f"v{k + 1}_" for k in range(len(models)))
    dofs, wheels, d0, w0 = [], [], 0, 0
    for m in models:
        dofs.append(slice(d0, d0 + m.n_dof))
        wheels.append(slice(w0, w0 + m.n_wheels))
        d0, w0 = d0 + m.n_dof, w0 + m.n_wheels
    return combine(models, prefixes), tuple(dofs), tuple(wheels)


@dataclass(frozen=True)
class WheelKinematics:
    """Where each wheel of the combined vehicle is: per wheel (n_w,) arrays, the
    front-axle start of its vehicle [m], its signed speed dir v [m/s], its vehicle's
    direction (+1.0 or -1.0), its offset behind its vehicle's front axle [m] and its
    lane."""

    front_start: np.ndarray
    speed: np.ndarray
    direction: np.ndarray
    offset: np.ndarray
    lane: np.ndarray

    def positions(self, t) -> np.ndarray:
        """x_i(t) = start + dir v t - dir offset_i [m], shape t.shape + (n_w,)."""
        t = np.asarray(t, dtype=float)
        return (self.front_start + self.speed * t[..., None]) - self.direction * self.offset


def wheel_kinematics(scenario: Scenario, vehicle_wheels, vehicle: VehicleModel) -> WheelKinematics:
    """The ``WheelKinematics`` of the scenario's vehicles (``traffic_model``)."""
    nw = vehicle.n_wheels
    start, speed, direction, lane = (np.empty(nw) for _ in range(4))
    for tv, w in zip(scenario.vehicles, vehicle_wheels):
        start[w], direction[w], lane[w] = tv.start, float(tv.direction), tv.lane
        speed[w] = direction[w] * tv.speed
    return WheelKinematics(front_start=start, speed=speed, direction=direction,
                           offset=vehicle.axle_offset, lane=lane.astype(int))


def lane_profiles(scenario: Scenario, profile: RoadProfile | None = None) -> dict:
    """{lane: RoadProfile} of the lanes the vehicles use: lane 0 is ``profile`` (or
    the scenario's road), lane k that of ``road.lane_road(road, k)``; a smooth or
    measured road is the same profile in every lane."""
    road = scenario.road
    lanes = sorted({tv.lane for tv in scenario.vehicles} | {0})
    base = road_profile(road) if profile is None else profile
    if road.smooth or road.profile is not None:
        return {k: base for k in lanes}
    return {k: base if k == 0 else road_profile(lane_road(road, k)) for k in lanes}


@dataclass(frozen=True)
class Crossing:
    """Everything a solver needs, precomputed on the time grid (SI units)."""

    scenario: Scenario
    vehicle: VehicleModel
    basis: ModalBasis
    profile: RoadProfile
    """The profile of lane 0 (the scenario's ``road``)."""
    t: np.ndarray
    """(n_t,) times [s]."""
    positions: np.ndarray
    """(n_t, n_wheels) wheel positions along the road [m]."""
    road: np.ndarray
    """(n_t, n_wheels) road elevation under each wheel [m, up]."""
    road_rate: np.ndarray
    """(n_t, n_wheels) time rate of the road elevation, (dir v) dr/dx [m/s]
    (``wheel_speed``)."""
    shapes: np.ndarray
    """(n_t, n_wheels, N) mode shapes at the wheels (zero off the span)."""
    slopes: np.ndarray
    """(n_t, n_wheels, N) mode-shape slopes at the wheels."""
    kinematics: WheelKinematics
    """Per wheel: start, signed speed, direction, offset, lane."""
    vehicle_dofs: tuple
    """Per vehicle of ``scenario.vehicles``: the slice of its DOFs in ``vehicle``."""
    vehicle_wheels: tuple
    """Per vehicle: the slice of its wheels in ``vehicle`` (and in the wheel axes)."""
    profiles: dict
    """{lane: RoadProfile} of the lanes in use (``lane_profiles``)."""

    @property
    def dt(self) -> float:
        return self.scenario.run.time_step

    @property
    def n_steps(self) -> int:
        return self.t.size - 1

    @property
    def wheel_speed(self) -> np.ndarray:
        """(n_w,) signed speed dir v of each wheel [m/s] (negative toward -x): the
        factor of the deck-slope term v phi'(x) q of the contact velocity and of the
        road rate r' = dir v dr/dx."""
        return self.kinematics.speed

    @property
    def wheel_lanes(self) -> np.ndarray:
        """(n_w,) lane of each wheel."""
        return self.kinematics.lane

    def positions_at(self, t) -> np.ndarray:
        """Wheel positions [m] at any times t, shape t.shape + (n_w,)."""
        return self.kinematics.positions(t)

    def road_at(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(r, r') under the wheels at positions x (..., n_w) [m]: each wheel's
        elevation from its lane's profile [m, up] and its rate dir v dr/dx [m/s]."""
        return road_under(self.profiles, self.kinematics, np.asarray(x, dtype=float))


def road_under(profiles: dict, kinematics: WheelKinematics, x: np.ndarray):
    """(r, r') under the wheels at positions x (..., n_w): the lane of each wheel
    from ``profiles`` ({lane: RoadProfile}); r' = (dir v) dr/dx."""
    lanes = kinematics.lane
    if len(profiles) == 1 or np.all(lanes == lanes[0]):
        p = profiles[int(lanes[0])]
        return p.elevation(x), kinematics.speed * p.slope(x)
    r, slope = np.empty_like(x), np.empty_like(x)
    for lane, p in profiles.items():
        on = lanes == lane
        if np.any(on):
            r[..., on], slope[..., on] = p.elevation(x[..., on]), p.slope(x[..., on])
    return r, kinematics.speed * slope


def wheel_positions(scenario: Scenario, vehicle: VehicleModel, t) -> np.ndarray:
    """Positions [m] of each wheel of the scenario's vehicles at times t, shape
    t.shape + (n_wheels,) (``vehicle`` the model of ``traffic_model``)."""
    _, _, wheels = traffic_model(scenario)
    return wheel_kinematics(scenario, wheels, vehicle).positions(t)


def check_profile_covers(profile: RoadProfile, positions: np.ndarray,
                         name: str = "road profile") -> None:
    lo, hi = float(positions.min()), float(positions.max())
    if not profile.covers(lo, hi):
        raise ValueError(f"{name} covers x = {profile.x[0]:g} .. {profile.x[-1]:g} m, "
                         f"the wheels travel x = {lo:g} .. {hi:g} m "
                         "(approach + span + wheelbase): supply a longer profile")


def omega_bound(vehicle: VehicleModel, basis: ModalBasis) -> float:
    """An upper bound [rad/s] of the highest natural frequency of the coupled system.

    K(t) = blockdiag(K_v, Omega^2) + sum_i k_i (phi_i phi_i^T - e_i phi_i^T - phi_i e_i^T)
    with M = blockdiag(M_v, I); each coupling term is bounded in the M-norm by
    k_i (|phi_i|^2 + 2 |phi_i| / sqrt(m_i)), so by Weyl's inequality
    omega_max^2 <= max(lambda_max(K_v, M_v), omega_N^2) + sum_i k_i (phi^2 + 2 phi / sqrt(m_i))
    with phi the largest |phi(x)| over the span (sampled at the nodes and midpoints).
    """
    lam_v = float(np.max(np.real(scipy.linalg.eigvals(vehicle.stiffness, vehicle.mass))))
    xs = np.linspace(0.0, basis.span, 4 * basis.elements + 1)
    phi = float(np.max(np.linalg.norm(basis.shapes(xs), axis=-1)))
    m_c = np.diag(vehicle.mass)[vehicle.contact_dof]
    coupling = float(np.sum(vehicle.contact_stiffness * (phi**2 + 2 * phi / np.sqrt(m_c))))
    return math.sqrt(max(lam_v, float(basis.omega[-1]) ** 2) + coupling)


def check_newmark_stability(scenario: Scenario, vehicle: VehicleModel,
                            basis: ModalBasis) -> None:
    """Newmark with 2 beta < gamma is only conditionally stable: dt omega_max must
    stay below Omega_crit = 1 / sqrt(gamma/2 - beta) (undamped limit); raise a
    ValueError naming run.time_step and run.beta if the bound of the coupled system's
    highest frequency says the run could diverge."""
    run = scenario.run
    if 2.0 * run.beta >= run.gamma:                       # unconditionally stable
        return
    limit = 1.0 / math.sqrt(0.5 * run.gamma - run.beta)
    omega = omega_bound(vehicle, basis)
    if run.time_step * omega >= limit:
        raise ValueError(f"Run.time_step = {run.time_step!r}: Newmark beta = {run.beta!r}, "
                         f"gamma = {run.gamma!r} is only conditionally stable, dt omega_max "
                         f"must stay below {limit:.4g}; the highest frequency may reach "
                         f"{omega:.4g} rad/s, so use time_step < {limit / omega:.3g} s or "
                         "beta >= gamma/2")


ROWS = 256
"""Time steps whose mode shapes at the wheels are evaluated together (the
interpolation gathers 4 N values per wheel and step: in blocks that stay in
cache, ~7x faster for 200 modes than all steps at once)."""


def _by_rows(evaluate, x: np.ndarray) -> np.ndarray:
    """evaluate(x) (x (n_t, n_w) -> (n_t, n_w, N)) in blocks of ``ROWS`` steps."""
    if x.shape[0] <= ROWS:
        return evaluate(x)
    return np.concatenate([evaluate(x[a:a + ROWS]) for a in range(0, x.shape[0], ROWS)])


def crossing(scenario: Scenario, profile: RoadProfile | None = None,
             basis: ModalBasis | None = None) -> Crossing:
    """Set up a crossing; ``profile`` and ``basis`` may be passed to reuse them.

    Raises ValueError if the profile does not cover the wheels' travel or the
    Newmark parameters are unstable for the time step (``check_newmark_stability``),
    and as ``road.road_profile`` does for a bad measured profile. ``profile`` is
    lane 0's; other lanes' are drawn from ``road.lane_road`` of the scenario's road."""
    vehicle, dofs, wheels = traffic_model(scenario)
    kinematics = wheel_kinematics(scenario, wheels, vehicle)
    basis = modal_basis(scenario.bridge) if basis is None else basis
    basis = on_wheel_lanes(basis, scenario.bridge, kinematics.lane)   # a deck's lanes
    check_newmark_stability(scenario, vehicle, basis)
    profiles = lane_profiles(scenario, profile)
    n = step_count(scenario)
    t = np.arange(n + 1) * scenario.run.time_step
    x = kinematics.positions(t)
    for lane, p in profiles.items():
        if not np.any(kinematics.lane == lane):
            continue
        check_profile_covers(p, x[:, kinematics.lane == lane],
                             "road profile" if scenario.road.profile is None
                             else f"Road.profile = {scenario.road.profile!r}")
    r, r_rate = road_under(profiles, kinematics, x)
    return Crossing(
        scenario=scenario, vehicle=vehicle, basis=basis, profile=profiles[0], t=t,
        positions=x, road=r, road_rate=r_rate,
        shapes=_by_rows(basis.shapes, x), slopes=_by_rows(basis.slopes, x),
        kinematics=kinematics,
        vehicle_dofs=dofs, vehicle_wheels=wheels, profiles=profiles)
