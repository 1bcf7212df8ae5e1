"""Monolithic solvers of a crossing: the coupled VBI system (``coupled``) by
Newmark, moving constant axle forces (no interaction), and the quasi-static crossing
(static reference).

Every solver returns a ``Result`` on the crossing's time grid t_n = n dt (SI units;
deflections up positive, contact forces positive pushing the deck down).
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from .coupled import (condensed_march_pays, coupled_constant_matrices, coupled_system_at,
                      initial_displacement_acceleration, initial_state, march,
                      march_condensed, newmark_coefficients, operator_chunks,
                      state_buffer)
from .crossing import Crossing
from .crossing import crossing as make_crossing
from .params import Scenario
from .results import Result
from .presets import vehicle_label
from .vehicle import static_axle_loads

__all__ = [
    "bridge_arrays", "coupled_contact_forces", "integrate_modal", "integrate_vbi",
    "integrate_vbi_reference", "run_info", "simulate", "simulate_moving_loads", "simulate_vbi", "static_crossing",
    "static_loads_for", "traffic_info", "vbi_result",
]


def integrate_vbi_reference(crossing: Crossing):
    """The straightforward loop (the reference): per step rebuild C, K, Q with
    ``coupled_system_at`` and solve the (n_dof + N)^2 effective system. Returns the
    (z, z', z'') histories, each (n_t, n)."""
    co = newmark_coefficients(crossing)
    mass, damping0, stiffness0 = coupled_constant_matrices(crossing)
    n_t, n = crossing.t.size, mass.shape[0]
    z, zd, zdd = (np.zeros((n_t, n)) for _ in range(3))
    z[0], zdd[0] = initial_displacement_acceleration(crossing, mass, damping0, stiffness0)
    for j in range(1, n_t):
        damping, stiffness, load = coupled_system_at(crossing, j, mass, damping0, stiffness0)
        rhs = load + co.history(mass, damping, z[j - 1], zd[j - 1], zdd[j - 1])
        z[j] = scipy.linalg.solve(co.effective_matrix(mass, damping, stiffness), rhs)
        zd[j], zdd[j] = co.update(z[j], z[j - 1], zd[j - 1], zdd[j - 1])
    return z, zd, zdd


def integrate_vbi(crossing: Crossing, chunks=None):
    """Newmark integration of the coupled system: (z, z', z'') histories, each
    (n_t, n). The same scheme as ``integrate_vbi_reference``: with few unknowns
    the per-step operators built in batches, one matrix-vector product per step;
    with many (``coupled.condensed_march_pays``) one condensed solve per step
    (``coupled.march_condensed``). ``chunks`` may hold what a step takes
    (``coupled.linear_chunks``) of a crossing with the same kinematics: it does
    not depend on the road."""
    mass, damping0, stiffness0 = coupled_constant_matrices(crossing)
    n = mass.shape[0]
    if condensed_march_pays(crossing):
        x = march_condensed(crossing, chunks)
        return tuple(np.ascontiguousarray(x[:, k]) for k in range(3))
    x = state_buffer(crossing, crossing.road, crossing.road_rate,
                     initial_state(crossing, mass, damping0, stiffness0))
    march(x, operator_chunks(crossing, mass, damping0, stiffness0) if chunks is None
          else chunks)
    return (np.ascontiguousarray(x[:, :n]), np.ascontiguousarray(x[:, n:2 * n]),
            np.ascontiguousarray(x[:, 2 * n:3 * n]))


def integrate_modal(crossing: Crossing, forces: np.ndarray):
    """Newmark integration of the uncoupled modal equations
    q'' + 2 zeta omega q' + omega^2 q = -sum_i phi(x_i) F_i from rest (q = 0),
    forces (n_t, n_w) [N] positive down. Returns (q, q', q''), each (n_t, N)."""
    co = newmark_coefficients(crossing)
    omega = crossing.basis.omega
    cd = 2.0 * crossing.basis.damping_ratio * omega
    kd = omega**2
    load = -np.einsum("tin,ti->tn", crossing.shapes, forces)
    n_t = crossing.t.size
    q, qd, qdd = (np.zeros((n_t, omega.size)) for _ in range(3))
    qdd[0] = load[0]
    keff = co.effective_matrix(1.0, cd, kd)               # the diagonal system, M = I
    for j in range(1, n_t):
        of_mass, of_damping = co.history_terms(q[j - 1], qd[j - 1], qdd[j - 1])
        q[j] = (load[j] + of_mass + cd * of_damping) / keff
        qd[j], qdd[j] = co.update(q[j], q[j - 1], qd[j - 1], qdd[j - 1])
    return q, qd, qdd


def bridge_arrays(crossing: Crossing, q: np.ndarray, forces: np.ndarray):
    """(arrays, units) of the bridge side: wheel positions, road, deck displacement
    under each wheel and at ``Bridge.reference_midspan`` (up positive), contact
    forces, and q (n_t, N)."""
    arrays, units = {}, {}
    deck = np.einsum("tin,tn->ti", crossing.shapes, q)
    mid = crossing.basis.shapes(np.array([crossing.scenario.bridge.reference_midspan]))[0]
    arrays["midspan_displacement"] = q @ mid
    units["midspan_displacement"] = "m"
    for i, wheel in enumerate(crossing.vehicle.wheel_names):
        for name, value, unit in (("position", crossing.positions[:, i], "m"),
                                  ("road", crossing.road[:, i], "m"),
                                  ("displacement", deck[:, i], "m"),
                                  ("force", forces[:, i], "N")):
            arrays[f"{wheel}_{name}"] = value
            units[f"{wheel}_{name}"] = unit
    arrays["q"] = q
    units["q"] = "m_sqrtkg"
    return arrays, units


def run_info(crossing: Crossing, method: str, **extra) -> dict:
    """The ``Result.info`` of a run of the crossing: method, time step [s], speed
    [m/s], road class and seed, frequencies [Hz], static axle loads [N], wheel
    names (front to rear), axle offsets behind the front axle [m], ``vehicles``
    (``traffic_info``) and ``extra``."""
    s = crossing.scenario
    return dict(method=method, time_step=s.run.time_step, speed=s.run.speed,
                road_class=s.road.road_class, seed=s.road.seed,
                frequencies_hz=crossing.basis.frequencies_hz.tolist(),
                static_axle_loads=crossing.vehicle.static_loads.tolist(),
                wheel_names=list(crossing.vehicle.wheel_names),
                axle_offsets=crossing.vehicle.axle_offset.tolist(),
                vehicles=traffic_info(crossing), **extra)


def traffic_info(crossing: Crossing) -> list:
    """Per vehicle of ``Scenario.vehicles``: ``name`` (``presets.vehicle_label``),
    ``speed`` [m/s], ``direction`` (+1 / -1), ``lane``, ``start`` (front axle at
    t = 0 [m]) and ``wheel_names`` (its wheels in the combined model)."""
    names = crossing.vehicle.wheel_names
    return [dict(name=vehicle_label(tv.vehicle),
                 speed=float(tv.speed), direction=tv.direction, lane=tv.lane,
                 start=float(tv.start), wheel_names=list(names[w]))
            for tv, w in zip(crossing.scenario.vehicles, crossing.vehicle_wheels)]


def coupled_contact_forces(crossing: Crossing, z, zd) -> np.ndarray:
    """(n_t, n_w) contact forces [N, positive down] of the linear tyres from the
    histories of z = [vehicle DOFs, q] and z' (each (n_t, n))."""
    nv = crossing.vehicle.n_dof
    q, qd = z[:, nv:], zd[:, nv:]
    deck = np.einsum("tin,tn->ti", crossing.shapes, q)
    deck_rate = np.einsum("tin,tn->ti", crossing.shapes, qd) \
        + crossing.wheel_speed * np.einsum("tin,tn->ti", crossing.slopes, q)
    return crossing.vehicle.contact_forces(z[:, :nv], zd[:, :nv], deck + crossing.road,
                                           deck_rate + crossing.road_rate)


def vbi_result(crossing: Crossing, z, zd, zdd, method: str = "monolithic", active=None,
               **info) -> Result:
    """Result of a coupled run from the histories of z = [vehicle DOFs, q] (each
    (n_t, n)): the ``bridge_arrays``, the vehicle DOFs and the body acceleration.
    ``active`` (n_t, n_w) bool, for unilateral tyres, zeroes the force of an
    airborne wheel and adds ``<wheel>_contact`` (1 on the road, 0 in the air)."""
    vehicle = crossing.vehicle
    nv = vehicle.n_dof
    q = z[:, nv:]
    forces = coupled_contact_forces(crossing, z, zd)
    if active is not None:
        forces = np.where(active, forces, 0.0)
    arrays, units = bridge_arrays(crossing, q, forces)
    if active is not None:
        for i, wheel in enumerate(vehicle.wheel_names):
            arrays[f"{wheel}_contact"] = active[:, i].astype(float)
            units[f"{wheel}_contact"] = ""
    for j, (name, unit) in enumerate(zip(vehicle.dof_names, vehicle.dof_units)):
        arrays[name] = z[:, j]
        units[name] = unit
    arrays["body_acceleration"] = zdd[:, 0]
    units["body_acceleration"] = "m/s2"
    lift_off = bool(np.any(forces < 0.0)) if active is None else bool(not np.all(active))
    return Result(crossing.t, arrays, units,
                  info=run_info(crossing, method, vbi=True, wheel_lift_off=lift_off, **info))


def simulate_vbi(crossing: Crossing) -> Result:
    """The coupled vehicle-bridge crossing (monolithic Newmark) with linear tyres
    (``info["contact"] = "linear"``; ``unilateral.simulate_vbi_unilateral`` lets
    the wheels lift off)."""
    return vbi_result(crossing, *integrate_vbi(crossing), contact="linear")


def simulate_moving_loads(crossing: Crossing) -> Result:
    """The crossing of constant axle forces W (no interaction, "no VBI")."""
    forces = np.broadcast_to(crossing.vehicle.static_loads, crossing.positions.shape)
    q, _, _ = integrate_modal(crossing, forces)
    arrays, units = bridge_arrays(crossing, q, np.array(forces))
    return Result(crossing.t, arrays, units,
                  info=run_info(crossing, "monolithic", vbi=False, wheel_lift_off=False))


def static_loads_for(scenario: Scenario) -> np.ndarray:
    """The static reference loads the run's ``static_loads`` option asks for [N],
    per wheel of ``Scenario.vehicles`` in order (the wheels of ``Crossing.vehicle``)."""
    sprung_only = scenario.run.static_loads == "sprung-only"
    return np.concatenate([static_axle_loads(tv.vehicle, sprung_only=sprung_only)
                           for tv in scenario.vehicles])


def static_crossing(crossing: Crossing | Scenario) -> Result:
    """Quasi-static crossing of the static reference loads (same modal basis), on the
    same time grid; deflections are those of the truncated modal model. The static
    reference of every impact factor (``metrics.impact_factors(result, static)``);
    given a Scenario, its crossing is set up first."""
    if isinstance(crossing, Scenario):
        crossing = make_crossing(crossing)
    loads = static_loads_for(crossing.scenario)
    forces = np.broadcast_to(loads, crossing.positions.shape)
    q = -np.einsum("tin,ti->tn", crossing.shapes, forces) / crossing.basis.omega**2
    arrays, units = bridge_arrays(crossing, q, np.array(forces))
    return Result(crossing.t, arrays, units,
                  info=run_info(crossing, "static", vbi=False,
                                static_loads_option=crossing.scenario.run.static_loads,
                                wheel_lift_off=False))


def simulate(scenario: Scenario, crossing: Crossing | None = None) -> Result:
    """The monolithic crossing the scenario asks for: moving loads (``Run.vbi``
    false), or VBI with the tyre contact of ``Run.contact`` (``"unilateral"``:
    ``unilateral.simulate_vbi_unilateral``; ``"linear"``: ``simulate_vbi``).
    ``crossing`` may be passed to reuse its set-up. Raises ValueError as
    ``crossing.crossing`` does (a profile too short, an unstable time step)."""
    crossing = make_crossing(scenario) if crossing is None else crossing
    if not scenario.run.vbi:
        return simulate_moving_loads(crossing)
    if scenario.run.contact == "unilateral":
        from .unilateral import simulate_vbi_unilateral   # it builds on this module
        return simulate_vbi_unilateral(crossing)
    return simulate_vbi(crossing)
