"""Vehicle models as linear systems on a rigid road.

The general planar vehicle (``params.PlanarVehicle``, docs/physics.md, section 3): body
b has bounce y_b and nose-up pitch theta_b about its centre of mass; axle i of body
b(i), at d_i ahead of that centre, has the hop y_ti. With the suspension
elongations e = B z, e_i = y_b(i) + d_i theta_b(i) - y_ti, the potential and
dissipation energies on a rigid road are

    V = 1/2 sum_i k_si e_i^2 + 1/2 sum_i k_ti y_ti^2
    D = 1/2 sum_i c_si e_i'^2 + 1/2 sum_i c_ti y_ti'^2,

so K = B^T diag(k_s) B + diag(k_t) on the hops, C likewise, and the kinetic energy
gives M = diag(m_b, J_b, m_ti). A tractor-semitrailer's pin ties
y_2 = y_1 + d_p theta_1 - e_p theta_2; z = T z_r removes y_2, and the reduced
matrices are T^T (.) T (the virtual work of the pin force vanishes on T's range:
the pin carries a vertical force and no moment). The DOFs are
[y_s, theta, (theta_2), y_t1 .. y_tn] (a quarter-car, one body on one axle: [y_s,
y_t1]). The half-car is one body with two axles at d_1 = +a1 and d_2 = -a2, and
its matrices are those of ``planar_matrices`` bit for bit.

DOFs are measured from static equilibrium on a rigid, smooth road, so gravity enters
only through the static axle loads ``W``. Each wheel ties one DOF (``contact_dof``)
to the road through a contact spring (the tyre) of stiffness ``contact_stiffness``
and damping ``contact_damping``; the stiffness and damping matrices include those
springs on the diagonal, so on a rigid road

    M u'' + C u' + K u = S (k_c y_c + c_c y_c')

with ``S`` the (n_dof x n_wheel) selection matrix and y_c the contact displacement
(deck deflection + road elevation) under each wheel, positive up. The contact force
on the deck, positive pushing it down, is F = W + k_c (y_c - u_c) + c_c (y_c' - u_c').
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .params import GRAVITY, HalfCar, PlanarVehicle, SprungMass, Vehicle

__all__ = ["VehicleModel", "combine", "constraint_matrix", "half_car_matrices",
           "planar_matrices", "static_axle_loads", "vehicle_model"]


@dataclass(frozen=True)
class VehicleModel:
    """Matrices and wheel data of a vehicle (SI units)."""

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    dof_names: tuple[str, ...]
    dof_units: tuple[str, ...]
    wheel_names: tuple[str, ...]
    contact_dof: np.ndarray
    """Index of the DOF resting on each wheel's contact spring."""
    contact_stiffness: np.ndarray
    """Contact (tyre) stiffness per wheel [N/m]."""
    contact_damping: np.ndarray
    """Contact (tyre) damping per wheel [N s/m]."""
    axle_offset: np.ndarray
    """Distance of each axle behind the front axle [m] (0 for the front axle)."""
    static_loads: np.ndarray
    """Static axle loads W [N], positive down."""

    @property
    def n_dof(self) -> int:
        return self.mass.shape[0]

    @property
    def n_wheels(self) -> int:
        return self.contact_dof.size

    def selection(self) -> np.ndarray:
        """(n_dof, n_wheel) matrix with a 1 at (contact_dof[i], i)."""
        s = np.zeros((self.n_dof, self.n_wheels))
        s[self.contact_dof, np.arange(self.n_wheels)] = 1.0
        return s

    def contact_forces(self, displacement, velocity, y_contact, v_contact) -> np.ndarray:
        """Contact forces F = W + k_c (y_c - u_c) + c_c (y_c' - u_c') [N], positive
        pushing the deck down, shape (..., n_wheel): from the vehicle's DOF
        displacements and velocities (..., n_dof) and the contact displacement y_c [m]
        and velocity y_c' [m/s] under each wheel (..., n_wheel), up positive."""
        u = np.asarray(displacement)
        u_rate = np.asarray(velocity)
        return (self.static_loads
                + self.contact_stiffness * (np.asarray(y_contact) - u[..., self.contact_dof])
                + self.contact_damping * (np.asarray(v_contact) - u_rate[..., self.contact_dof]))


def _two_support_loads(positions, loads, p, q):
    """Reactions (R_p, R_q) of a rigid beam on two supports at p and q under point
    loads (positions, loads): moment balance about q, then about p."""
    r_p = sum(f * (x - q) for x, f in zip(positions, loads)) / (p - q)
    r_q = sum(f * (p - x) for x, f in zip(positions, loads)) / (p - q)
    return r_p, r_q


def _statically_determinate(vehicle: PlanarVehicle) -> bool:
    """Every body on exactly two supports (its axles, and the pin for each body of
    a tractor-semitrailer), or a quarter-car."""
    if len(vehicle.bodies) == 1:
        return len(vehicle.bodies[0].axles) <= 2
    return len(vehicle.bodies[1].axles) == 1 and len(vehicle.bodies[0].axles) == 2


def _planar_static_axle_loads(vehicle: PlanarVehicle, sprung_only: bool) -> np.ndarray:
    """Static axle loads [N] of a planar vehicle on a rigid level road.

    Statically determinate (two supports per body): from the equilibrium of each
    body, the trailer first (its pin reaction loads the tractor). Otherwise (three
    or more supports on one body, e.g. a tandem or tridem group) the vehicle is
    statically indeterminate and the loads depend on the spring stiffnesses: they
    are the tyre forces -k_t y_t of the static solution K u = T^T f_g of the linear
    spring system under gravity (rigid level road)."""
    unsprung = 0.0 if sprung_only else 1.0
    if _statically_determinate(vehicle):         # masses [kg] per axle, times g
        if vehicle.quarter_car:
            body = vehicle.bodies[0]
            return GRAVITY * np.array([body.mass + unsprung * body.axles[0].mass])
        if len(vehicle.bodies) == 1:
            body = vehicle.bodies[0]
            (a, b) = body.axles
            w1, w2 = _two_support_loads([0.0], [body.mass], a.position, b.position)
            return GRAVITY * np.array([w1 + unsprung * a.mass, w2 + unsprung * b.mass])
        tractor, trailer = vehicle.bodies
        (c,) = trailer.axles
        pin, w3 = _two_support_loads([0.0], [trailer.mass], vehicle.pin_trailer, c.position)
        (a, b) = tractor.axles
        w1, w2 = _two_support_loads([0.0, vehicle.pin_tractor], [tractor.mass, pin],
                                    a.position, b.position)
        loads = [w1 + unsprung * a.mass, w2 + unsprung * b.mass, w3 + unsprung * c.mass]
        return GRAVITY * np.array(loads)
    _, _, stiffness = planar_matrices(vehicle)
    t = constraint_matrix(vehicle)
    nb = len(vehicle.bodies)
    gravity = np.zeros(t.shape[0])               # on the unconstrained DOFs, up +
    gravity[0:2 * nb:2] = [-b.mass * GRAVITY for b in vehicle.bodies]
    gravity[2 * nb:] = [-unsprung * a.mass * GRAVITY for a in vehicle.axles]
    u = np.linalg.solve(stiffness, t.T @ gravity)
    tyres = np.array([a.tyre_stiffness for a in vehicle.axles])
    return -tyres * u[-len(tyres):]


def static_axle_loads(vehicle: Vehicle, sprung_only: bool = False) -> np.ndarray:
    """Static axle loads [N], front to rear. Half-car: W1 = (m_s a2/a + m_t1) g,
    W2 = (m_s a1/a + m_t2) g; a planar vehicle as ``_planar_static_axle_loads``.

    ``sprung_only`` leaves the axle masses out, the choice that reproduces the
    paper's 6.1 mm static deflection.
    """
    if isinstance(vehicle, SprungMass):
        return np.array([vehicle.mass * GRAVITY])
    if isinstance(vehicle, HalfCar):
        vehicle = vehicle.as_planar()
    return _planar_static_axle_loads(vehicle, sprung_only)


def constraint_matrix(vehicle: PlanarVehicle) -> np.ndarray:
    """T (n_full, n_dof) with z = T z_r: z = [y_1, theta_1, (y_2, theta_2), y_t..]
    the unconstrained DOFs, z_r = [y_1, theta_1, (theta_2), y_t..] the vehicle's.
    The identity for one body on two or more axles; a quarter-car drops theta_1
    (z_r = [y_1, y_t1]); for a tractor-semitrailer the row of y_2 is the pin
    constraint y_2 = y_1 + d_p theta_1 - e_p theta_2."""
    nb, na = len(vehicle.bodies), len(vehicle.axles)
    if vehicle.quarter_car:                      # theta = 0: no pitch DOF
        t = np.zeros((3, 2))
        t[0, 0] = t[2, 1] = 1.0
        return t
    if nb == 1:
        return np.eye(2 + na)
    t = np.zeros((4 + na, 3 + na))
    t[0, 0] = t[1, 1] = t[3, 2] = 1.0
    t[2, :3] = [1.0, vehicle.pin_tractor, -vehicle.pin_trailer]
    t[4:, 3:] = np.eye(na)
    return t


def planar_matrices(vehicle: PlanarVehicle) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, C, K of a planar vehicle on a rigid road (tyre springs and dashpots on the
    hop diagonal), on the DOFs [y_s, theta, (theta_2), y_t1 .. y_tn] (SI units)."""
    nb, axles = len(vehicle.bodies), vehicle.axles
    na = len(axles)
    n = 2 * nb + na
    mass = np.diag([m for b in vehicle.bodies for m in (b.mass, b.pitch_inertia)]
                   + [a.mass for a in axles])
    b = np.zeros((na, n))                        # e = b @ z, suspension elongations
    i = 0
    for k, body in enumerate(vehicle.bodies):
        for axle in body.axles:
            b[i, 2 * k] = 1.0
            b[i, 2 * k + 1] = axle.position
            b[i, 2 * nb + i] = -1.0
            i += 1
    hops = np.arange(2 * nb, n)

    def assemble(suspension, tyre):
        matrix = b.T @ np.diag(suspension) @ b
        matrix[hops, hops] += tyre
        return _symmetric(matrix)

    stiffness = assemble(np.array([a.suspension_stiffness for a in axles]),
                         np.array([a.tyre_stiffness for a in axles]))
    damping = assemble(np.array([a.suspension_damping for a in axles]),
                       np.array([a.tyre_damping for a in axles]))
    if nb == 1 and not vehicle.quarter_car:
        return mass, damping, stiffness
    t = constraint_matrix(vehicle)
    return (_symmetric(t.T @ mass @ t), _symmetric(t.T @ damping @ t),
            _symmetric(t.T @ stiffness @ t))


def _symmetric(a: np.ndarray) -> np.ndarray:
    """(A + A^T) / 2: the products above are symmetric only to round-off (and
    exactly, bit for bit, where they already were)."""
    return 0.5 * (a + a.T)


def half_car_matrices(car: HalfCar) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, C, K (4 x 4 each; kg, kg m^2, N s/m, N/m ...) of the half-car for
    [y_s, theta, y_t1, y_t2] on a rigid road (the tyre springs on the diagonal):
    ``planar_matrices`` of one body with axles at +a1 and -a2.

    Theta is positive nose-up; suspension deflections d1 = y_s + a1 theta - y_t1 and
    d2 = y_s - a2 theta - y_t2 (docs/physics.md, section 3).
    """
    return planar_matrices(car.as_planar())


def _planar_model(vehicle: PlanarVehicle, wheel_names=None) -> VehicleModel:
    m, c, k = planar_matrices(vehicle)
    nb, axles = len(vehicle.bodies), vehicle.axles
    na = len(axles)
    if wheel_names is None:
        wheel_names = ("front", "rear") if na == 2 else tuple(f"axle{i + 1}"
                                                              for i in range(na))
    bodies = (("y_s",) if vehicle.quarter_car else ("y_s", "theta")) if nb == 1 \
        else ("y_s", "theta", "theta_2")
    hops = tuple(f"y_t{i + 1}" for i in range(na))
    return VehicleModel(
        mass=m, damping=c, stiffness=k,
        dof_names=bodies + hops,
        dof_units=("m",) + ("rad",) * (len(bodies) - 1) + ("m",) * na,
        wheel_names=tuple(wheel_names),
        contact_dof=np.arange(len(bodies), len(bodies) + na),
        contact_stiffness=np.array([a.tyre_stiffness for a in axles]),
        contact_damping=np.array([a.tyre_damping for a in axles]),
        axle_offset=np.array(vehicle.axle_offsets),
        static_loads=_planar_static_axle_loads(vehicle, sprung_only=False),
    )


def vehicle_model(vehicle: Vehicle) -> VehicleModel:
    """The linear model of a half-car, planar or sprung-mass vehicle. The wheels are
    named ``front`` and ``rear`` for two axles, else ``axle1`` .. ``axleN`` front to
    rear."""
    if isinstance(vehicle, HalfCar):
        return _planar_model(vehicle.as_planar())
    if isinstance(vehicle, PlanarVehicle):
        return _planar_model(vehicle)
    if isinstance(vehicle, SprungMass):
        return VehicleModel(
            mass=np.array([[vehicle.mass]]),
            damping=np.array([[vehicle.damping]]),
            stiffness=np.array([[vehicle.stiffness]]),
            dof_names=("y_v",), dof_units=("m",),
            wheel_names=("front",),
            contact_dof=np.array([0]),
            contact_stiffness=np.array([vehicle.stiffness]),
            contact_damping=np.array([vehicle.damping]),
            axle_offset=np.array([0.0]),
            static_loads=static_axle_loads(vehicle),
        )
    raise TypeError(f"unknown vehicle type {type(vehicle).__name__}")


def combine(models, prefixes) -> VehicleModel:
    """The vehicles ``models`` side by side as one ``VehicleModel``: block-diagonal
    M, C, K (the vehicles interact only through the deck), DOFs and wheels in the
    order of ``models``, each name prefixed by its vehicle's prefix (e.g. ``v1_``,
    ``v2_``; one model with prefix "" is returned unchanged). ``contact_dof`` is
    shifted to the combined DOF numbering; ``axle_offset`` stays per vehicle (each
    wheel's distance behind its own vehicle's front axle [m])."""
    models, prefixes = tuple(models), tuple(prefixes)
    if not models or len(models) != len(prefixes):
        raise ValueError(f"combine: {len(models)} models and {len(prefixes)} prefixes; "
                         "give one prefix per model (at least one)")
    if len(models) == 1 and prefixes[0] == "":
        return models[0]
    first_dof = np.cumsum([0] + [m.n_dof for m in models[:-1]])
    return VehicleModel(
        mass=scipy.linalg.block_diag(*(m.mass for m in models)),
        damping=scipy.linalg.block_diag(*(m.damping for m in models)),
        stiffness=scipy.linalg.block_diag(*(m.stiffness for m in models)),
        dof_names=tuple(p + n for m, p in zip(models, prefixes) for n in m.dof_names),
        dof_units=tuple(u for m in models for u in m.dof_units),
        wheel_names=tuple(p + n for m, p in zip(models, prefixes) for n in m.wheel_names),
        contact_dof=np.concatenate([m.contact_dof + k for m, k in zip(models, first_dof)]),
        contact_stiffness=np.concatenate([m.contact_stiffness for m in models]),
        contact_damping=np.concatenate([m.contact_damping for m in models]),
        axle_offset=np.concatenate([m.axle_offset for m in models]),
        static_loads=np.concatenate([m.static_loads for m in models]),
    )
