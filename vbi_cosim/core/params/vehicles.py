"""The vehicles: half-car, sprung mass and the general planar vehicle (bodies and
axles, a tractor-semitrailer joined at a pin)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from .checks import (LENGTH_RANGE, MASS_RANGE, STIFFNESS_RANGE, check, non_negative,
                     positive, within)


@dataclass(frozen=True)
class HalfCar:
    """Half-car (4 DOF: body bounce y_s, pitch theta, axle hops y_t1, y_t2).

    The front axle is ``front_axle_distance`` (a1) ahead of the centre of gravity,
    the rear axle ``rear_axle_distance`` (a2) behind it.
    """

    body_mass: float
    """Sprung (body) mass m_s [kg]."""
    pitch_inertia: float
    """Body pitch moment of inertia J [kg m^2]."""
    front_axle_mass: float
    """Front unsprung mass m_t1 [kg]."""
    rear_axle_mass: float
    """Rear unsprung mass m_t2 [kg]."""
    front_suspension_stiffness: float
    """k_s1 [N/m]."""
    rear_suspension_stiffness: float
    """k_s2 [N/m]."""
    front_suspension_damping: float
    """c_s1 [N s/m]."""
    rear_suspension_damping: float
    """c_s2 [N s/m]."""
    front_tyre_stiffness: float
    """k_t1 [N/m]."""
    rear_tyre_stiffness: float
    """k_t2 [N/m]."""
    front_axle_distance: float
    """a1, centre of gravity to front axle [m]."""
    rear_axle_distance: float
    """a2, centre of gravity to rear axle [m]."""

    model = "half-car"

    def __post_init__(self):
        positive(self, "body_mass", "pitch_inertia", "front_axle_mass", "rear_axle_mass",
                 "front_suspension_stiffness", "rear_suspension_stiffness",
                 "front_tyre_stiffness", "rear_tyre_stiffness",
                 "front_axle_distance", "rear_axle_distance")
        non_negative(self, "front_suspension_damping", "rear_suspension_damping",
                     high=STIFFNESS_RANGE[1])
        within(self, MASS_RANGE, "body_mass", "front_axle_mass", "rear_axle_mass")
        within(self, (MASS_RANGE[0], MASS_RANGE[1] * 1e3), "pitch_inertia")
        within(self, STIFFNESS_RANGE, "front_suspension_stiffness",
               "rear_suspension_stiffness", "front_tyre_stiffness", "rear_tyre_stiffness")
        within(self, LENGTH_RANGE, "front_axle_distance", "rear_axle_distance")

    @property
    def wheelbase(self) -> float:
        """Axle spacing a = a1 + a2 [m]."""
        return self.front_axle_distance + self.rear_axle_distance

    n_dof = 4
    """y_s, theta, y_t1, y_t2."""

    def as_planar(self) -> "PlanarVehicle":
        """The same vehicle as a ``PlanarVehicle``: one body, the front axle at
        +a1 and the rear axle at -a2 from the centre of gravity, no tyre damping."""
        front = Axle(position=self.front_axle_distance, mass=self.front_axle_mass,
                     suspension_stiffness=self.front_suspension_stiffness,
                     suspension_damping=self.front_suspension_damping,
                     tyre_stiffness=self.front_tyre_stiffness)
        rear = Axle(position=-self.rear_axle_distance, mass=self.rear_axle_mass,
                    suspension_stiffness=self.rear_suspension_stiffness,
                    suspension_damping=self.rear_suspension_damping,
                    tyre_stiffness=self.rear_tyre_stiffness)
        return PlanarVehicle(bodies=(Body(mass=self.body_mass,
                                          pitch_inertia=self.pitch_inertia,
                                          axles=(front, rear)),),
                             name="half-car")


@dataclass(frozen=True)
class SprungMass:
    """A single mass on a spring-damper whose foot follows the deck (1 DOF)."""

    mass: float
    """Vehicle mass [kg]."""
    stiffness: float
    """Spring stiffness between mass and contact point [N/m]."""
    damping: float = 0.0
    """Damper between mass and contact point [N s/m]."""

    model = "sprung-mass"

    def __post_init__(self):
        positive(self, "mass", "stiffness")
        non_negative(self, "damping", high=STIFFNESS_RANGE[1])
        within(self, MASS_RANGE, "mass")
        within(self, STIFFNESS_RANGE, "stiffness")

    @property
    def wheelbase(self) -> float:
        return 0.0

    n_dof = 1
    """y_v."""


@dataclass(frozen=True)
class Axle:
    """One axle of a planar vehicle: an unsprung mass (hop y_t) on a tyre spring and
    dashpot to the road, hung from its body by a suspension spring and dashpot.

    The suspension elongation is y_b + position theta_b - y_t (y_b, theta_b the bounce
    and nose-up pitch of the body, docs/physics.md, section 3)."""

    position: float
    """Distance of the axle ahead (+) of the centre of mass of its body [m]
    (behind it: negative)."""
    mass: float
    """Unsprung mass (axle, wheels, brakes) [kg]."""
    suspension_stiffness: float
    """Suspension spring k_s between body and axle [N/m]."""
    suspension_damping: float
    """Suspension dashpot c_s [N s/m]."""
    tyre_stiffness: float
    """Tyre spring k_t between axle and road [N/m]."""
    tyre_damping: float = 0.0
    """Tyre dashpot c_t [N s/m]."""

    def __post_init__(self):
        check("Axle", "position", self.position, low=-LENGTH_RANGE[1],
              high=LENGTH_RANGE[1], low_open=False, high_open=False)
        positive(self, "mass", "suspension_stiffness", "tyre_stiffness")
        within(self, MASS_RANGE, "mass")
        within(self, STIFFNESS_RANGE, "suspension_stiffness", "tyre_stiffness")
        non_negative(self, "suspension_damping", "tyre_damping", high=STIFFNESS_RANGE[1])


@dataclass(frozen=True)
class Body:
    """A rigid body of a planar vehicle (bounce and pitch about its centre of mass)
    and the axles hung from it, listed front to rear."""

    mass: float
    """Sprung mass [kg]."""
    pitch_inertia: float
    """Pitch moment of inertia about the centre of mass [kg m^2]."""
    axles: tuple
    """The body's axles (``Axle``), front to rear (decreasing ``position``)."""

    def __post_init__(self):
        positive(self, "mass", "pitch_inertia")
        within(self, MASS_RANGE, "mass")
        within(self, (MASS_RANGE[0], MASS_RANGE[1] * 1e3), "pitch_inertia")
        axles = tuple(self.axles) if isinstance(self.axles, (tuple, list)) else None
        if not axles or not all(isinstance(a, Axle) for a in axles):
            raise ValueError(f"Body.axles = {self.axles!r}: expected a non-empty list of Axle")
        object.__setattr__(self, "axles", axles)
        for i in range(1, len(axles)):
            if not axles[i].position < axles[i - 1].position:
                raise ValueError(f"Body.axles[{i}].position = {axles[i].position!r}: axles "
                                 "must be listed front to rear (strictly decreasing "
                                 f"position; axles[{i - 1}].position = "
                                 f"{axles[i - 1].position!r})")


@dataclass(frozen=True)
class PlanarVehicle:
    """A general planar vehicle: one rigid body with any number of axles (one
    axle, under the centre of mass: a quarter-car without pitch), or a
    tractor (``bodies[0]``) and a semitrailer (``bodies[1]``) joined at a
    fifth-wheel pin that carries a vertical force and no moment.

    The pin is ``pin_tractor`` ahead (+) of the tractor's centre of mass and
    ``pin_trailer`` ahead of the trailer's, so the constraint is
    y_1 + pin_tractor theta_1 = y_2 + pin_trailer theta_2 (docs/physics.md, section 3).
    ``name`` and ``citation`` say where the numbers come from (presets fill them)."""

    bodies: tuple
    """One ``Body``, or two (tractor, trailer)."""
    pin_tractor: float | None = None
    """Pin position ahead (+) of the tractor's centre of mass [m]; two bodies only."""
    pin_trailer: float | None = None
    """Pin position ahead (+) of the trailer's centre of mass [m]; two bodies only."""
    name: str = ""
    """A short name (the preset's)."""
    citation: str = ""
    """The published source(s) of the numbers, and what was assumed."""

    model = "planar"

    def __post_init__(self):
        bodies = tuple(self.bodies) if isinstance(self.bodies, (tuple, list)) else None
        if not bodies or len(bodies) > 2 or not all(isinstance(b, Body) for b in bodies):
            raise ValueError(f"PlanarVehicle.bodies = {self.bodies!r}: expected one Body, "
                             "or two (tractor, trailer)")
        object.__setattr__(self, "bodies", bodies)
        for name in ("name", "citation"):
            if not isinstance(getattr(self, name), str):
                raise ValueError(f"PlanarVehicle.{name} = {getattr(self, name)!r}: "
                                 "expected a string")
        if len(bodies) == 1:
            for name in ("pin_tractor", "pin_trailer"):
                if getattr(self, name) is not None:
                    raise ValueError(f"PlanarVehicle.{name} = {getattr(self, name)!r}: "
                                     "only a vehicle of two bodies has a pin")
            axles = bodies[0].axles
            if len(axles) == 1 and axles[0].position != 0.0:
                raise ValueError(f"PlanarVehicle.bodies[0].axles[0].position = "
                                 f"{axles[0].position!r}: a single body on one axle (a "
                                 "quarter-car, no pitch) needs the axle under its centre "
                                 "of mass (position 0); else give it two axles")
        else:
            for name in ("pin_tractor", "pin_trailer"):
                value = getattr(self, name)
                if value is None:
                    raise ValueError(f"PlanarVehicle.{name}: missing; a tractor-semitrailer "
                                     "needs the pin position on both bodies")
                check("PlanarVehicle", name, value, low=-LENGTH_RANGE[1],
                      high=LENGTH_RANGE[1], low_open=False, high_open=False)
            # With one axle, a body's pitch is held by the axle and the pin only if
            # they are at different places.
            for b, pin in ((0, self.pin_tractor), (1, self.pin_trailer)):
                axles = bodies[b].axles
                if len(axles) == 1 and axles[0].position == pin:
                    raise ValueError(f"PlanarVehicle.bodies[{b}].axles[0].position = "
                                     f"{axles[0].position!r}: the only axle of a body "
                                     "cannot sit at the pin")
            if len(bodies[0].axles) + len(bodies[1].axles) < 3:
                raise ValueError("PlanarVehicle.bodies: a tractor-semitrailer needs at "
                                 "least three axles in all (its three rigid DOFs)")
        offsets = self.axle_offsets
        for i in range(1, len(offsets)):
            if not offsets[i] > offsets[i - 1]:
                raise ValueError(f"PlanarVehicle: axle {i + 1} is {offsets[i]:g} m behind "
                                 f"the front axle, not behind axle {i} ({offsets[i - 1]:g} m):"
                                 " the axles must run front to rear")
        if len(offsets) > 1:
            within(self, LENGTH_RANGE, "wheelbase")

    def body_origins(self) -> tuple:
        """Position [m] of each body's centre of mass along the vehicle, forward
        positive, from the tractor's: (0,) or (0, pin_tractor - pin_trailer)."""
        if len(self.bodies) == 1:
            return (0.0,)
        return (0.0, self.pin_tractor - self.pin_trailer)

    @property
    def axles(self) -> tuple:
        """All axles, front to rear (the tractor's, then the trailer's)."""
        return tuple(a for b in self.bodies for a in b.axles)

    @property
    def axle_offsets(self) -> tuple:
        """Distance [m] of each axle behind the front axle (0 for the front axle)."""
        front = self.bodies[0].axles[0].position
        return tuple(front - (x0 + a.position)
                     for x0, b in zip(self.body_origins(), self.bodies) for a in b.axles)

    @property
    def wheelbase(self) -> float:
        """Front axle to rear axle [m]."""
        return self.axle_offsets[-1]

    @property
    def quarter_car(self) -> bool:
        """One body on one axle: bounce and hop only (no pitch)."""
        return len(self.bodies) == 1 and len(self.bodies[0].axles) == 1

    @property
    def n_dof(self) -> int:
        """Bounce and pitch per body, less one for the pin (or for the pitch of a
        quarter-car), plus one hop per axle."""
        return 2 * len(self.bodies) - (len(self.bodies) - 1) - int(self.quarter_car) \
            + len(self.axles)


Vehicle = Union[HalfCar, SprungMass, PlanarVehicle]
VEHICLE_MODELS = {"half-car": HalfCar, "sprung-mass": SprungMass}
"""The vehicle models a configuration file can give field by field. A
``PlanarVehicle`` (nested bodies and axles) comes from a preset (``presets``)."""
