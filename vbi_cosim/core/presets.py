"""Preset scenarios and vehicles.

Vehicle presets (``VEHICLE_PRESETS``, ``vehicle_preset(name)``) carry the source of
their numbers in ``VehiclePreset.citation`` (and a ``PlanarVehicle`` also in its own
``citation`` field); every value not taken from the cited source is marked there
as assumed or derived.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from .params import (GRAVITY, KMH, Axle, Body, Bridge, Girder, Girders, HalfCar, Lane,
                     PlanarVehicle, Road, Run, Scenario, Vehicle)

__all__ = ["PRESETS", "VEHICLE_PRESETS", "VehiclePreset", "continuous_3",
           "continuous_3_bridge", "eu_5_axle", "h20_44", "hl93_truck", "hs20_44", "preset",
           "preset_name", "teesta", "teesta_bridge", "teesta_deck", "teesta_deck_bridge",
           "vehicle_label", "vehicle_preset"]

TEESTA_PAPER = (
    "S. Adhikary, S. Rana, J. Tasnim, N. Islam, 'Dynamic Impact Factor Determination of "
    "an Existing Pre-stressed Concrete I-Girder Bridge Using Vehicle-Bridge Interaction "
    "Modelling', journal JCEC, 2021 (received 25 March 2021, available online 5 July "
    "2021; title and dates as its text states them, authors and journal from the "
    "publisher's page), Table 1 (H20-44 half-car after its refs. [8, 41])")

VBI_2D = (
    "D. Cantero, 'VBI-2D - Road vehicle-bridge interaction simulation tool and "
    "verification framework for Matlab', SoftwareX 26 (2024) 101725; the numbers are "
    "those of its example vehicle 'Vehicle_2A3' (2-axle tractor + articulation + "
    "3-axle semitrailer) in A01_VBI_input_and_run.m of "
    "github.com/DanielCanteroNTNU/VBI-2D (commit 17571dab3a45673e519668db22d66747a7a3bbf1)")


def h20_44() -> HalfCar:
    """The H20-44 half-car of the paper's Table 1."""
    return HalfCar(body_mass=17000.0, pitch_inertia=90000.0,
                   front_axle_mass=600.0, rear_axle_mass=1000.0,
                   front_suspension_stiffness=232e3, rear_suspension_stiffness=746e3,
                   front_suspension_damping=50e3, rear_suspension_damping=70e3,
                   front_tyre_stiffness=1.57e6, rear_tyre_stiffness=3.14e6,
                   front_axle_distance=3.8, rear_axle_distance=1.5)


def _design_truck(loads, spacings, name: str, code: str, pin_ahead: float = 0.3
                  ) -> PlanarVehicle:
    """A design-code tractor-semitrailer (steer, drive and trailer axle) that carries
    exactly the code's static axle ``loads`` [N] at the code's ``spacings`` [m].

    Axles: the steer axle is the paper's H20-44 front axle, the drive and trailer
    axles its rear axle (the HS20-44 tractor is AASHTO's H20-44 truck; the
    semitrailer axle carries the drive axle's load). Body masses and centres of
    mass follow from the loads by statics, with two assumptions: the fifth-wheel
    pin ``pin_ahead`` ahead of the drive axle, and the trailer's centre of mass
    midway between pin and trailer axle (a uniform payload). Pitch inertias assumed
    as m L^2 / 12 over the body's support span L (front to drive axle; pin to
    trailer axle). No tyre damping (the paper's Table 1 has none)."""
    car = h20_44()
    front = dict(mass=car.front_axle_mass, suspension_stiffness=car.front_suspension_stiffness,
                 suspension_damping=car.front_suspension_damping,
                 tyre_stiffness=car.front_tyre_stiffness)
    rear = dict(mass=car.rear_axle_mass, suspension_stiffness=car.rear_suspension_stiffness,
                suspension_damping=car.rear_suspension_damping,
                tyre_stiffness=car.rear_tyre_stiffness)
    w1, w2, w3 = loads
    l1, l2 = spacings
    s1 = w1 / GRAVITY - front["mass"]           # sprung shares [kg]
    s2 = w2 / GRAVITY - rear["mass"]
    s3 = w3 / GRAVITY - rear["mass"]
    span_trailer = l2 + pin_ahead
    pin = s3                                     # trailer CG midway: pin = axle share
    m2 = pin + s3
    m1 = s1 + s2 - pin
    x = (s1 * l1 - pin * pin_ahead) / m1         # tractor CG ahead of the drive axle
    tractor = Body(mass=m1, pitch_inertia=m1 * l1**2 / 12.0, axles=(
        Axle(position=l1 - x, **front), Axle(position=-x, **rear)))
    trailer = Body(mass=m2, pitch_inertia=m2 * span_trailer**2 / 12.0, axles=(
        Axle(position=-span_trailer / 2.0, **rear),))
    citation = (
        f"{code} (axle loads {w1 / 1e3:g} / {w2 / 1e3:g} / {w3 / 1e3:g} kN, spacings "
        f"{l1:g} m + {l2:g} m). Axle dynamic properties (masses, suspension springs "
        f"and dashpots, tyre springs): the H20-44 axles of {TEESTA_PAPER} (steer = its "
        "front axle; drive and semitrailer axles = its rear axle). Derived: body "
        "masses and centres of mass from the code's axle loads by statics. Assumed: "
        f"fifth-wheel pin {pin_ahead:g} m ahead of the drive axle; semitrailer centre "
        "of mass midway between pin and axle; pitch inertias m L^2/12 over each body's "
        "support span; no tyre damping. Planar: each axle is the sum of its two wheel "
        "lines.")
    return PlanarVehicle(bodies=(tractor, trailer), pin_tractor=pin_ahead - x,
                         pin_trailer=span_trailer / 2.0, name=name, citation=citation)


def hs20_44() -> PlanarVehicle:
    """AASHTO HS20-44 tractor-semitrailer: 8 / 32 / 32 kip (35.6 / 142.3 / 142.3 kN),
    14 ft + 14 ft (4.27 m + 4.27 m), the minimum trailer spacing (``_design_truck``
    says what is derived and assumed)."""
    return _design_truck((35.6e3, 142.3e3, 142.3e3), (4.27, 4.27), "hs20-44",
                         "AASHTO Standard Specifications for Highway Bridges, HS20-44 "
                         "truck")


def hl93_truck() -> PlanarVehicle:
    """AASHTO LRFD design truck (the truck of HL-93): 35 / 145 / 145 kN, 4.3 m +
    4.3 m (the minimum of the variable 4.3-9.0 m rear spacing)."""
    return _design_truck((35e3, 145e3, 145e3), (4.3, 4.3), "hl93-truck",
                         "AASHTO LRFD Bridge Design Specifications, art. 3.6.1.2.2, "
                         "design truck")


def eu_5_axle() -> PlanarVehicle:
    """A European 5-axle tractor-semitrailer of 40 t (2-axle tractor, tridem
    semitrailer), VBI-2D's example vehicle, already planar.

    VBI-2D measures axle coordinates d_j backwards from the body's centre of mass
    and its pitch nose-down; here position = -d_j (the elongation y_b + d_j theta
    is the same). Its pin is b_1 = 2.15 m behind the tractor's centre and
    a_2 = 6.15 m ahead of the trailer's."""
    def axle(d, m, ks, cs, kt, ct):
        return Axle(position=-d, mass=m, suspension_stiffness=ks, suspension_damping=cs,
                    tyre_stiffness=kt, tyre_damping=ct)
    tractor = Body(mass=4500.0, pitch_inertia=4604.0, axles=(
        axle(-0.5, 700.0, 400e3, 1e3, 1750e3, 1e4),
        axle(2.5, 1100.0, 1000e3, 1e3, 3500e3, 1e4)))
    trailer = Body(mass=31450.0, pitch_inertia=16302.0, axles=tuple(
        axle(d, 750.0, 750e3, 1e3, 3500e3, 1e4) for d in (1.8, 2.9, 4.0)))
    citation = (
        f"{VBI_2D}: body masses 4500 / 31450 kg, pitch inertias 4604 / 16302 kg m^2, "
        "suspension springs 400, 1000, 750, 750, 750 kN/m and dashpots 1 kN s/m, "
        "axle masses 700, 1100, 750, 750, 750 kg, tyre springs 1750, 3500, 3500, "
        "3500, 3500 kN/m and dashpots 10 kN s/m, axles at d = -0.5, 2.5 (tractor) and "
        "1.8, 2.9, 4.0 m (trailer), pin 2.15 m behind the tractor's and 6.15 m ahead of "
        "the trailer's centre of mass; 40 000 kg in all. Nothing assumed; signs "
        "converted (position = -d). Not checked here against the papers VBI-2D's "
        "example may come from. Note: its suspension dashpots give damping ratios "
        "near 0.5-1 % (leaf or air suspensions with dampers are nearer 5-20 %), so "
        "the truck bounces strongly on rough decks.")
    return PlanarVehicle(bodies=(tractor, trailer), pin_tractor=-2.15, pin_trailer=6.15,
                         name="eu-5-axle", citation=citation)


@dataclass(frozen=True)
class VehiclePreset:
    """A named vehicle and the source of its numbers."""

    name: str
    """The name ``vbi-cosim --vehicle NAME`` takes."""
    make: Callable[[], Vehicle]
    """Builds the vehicle."""
    citation: str
    """Where the numbers come from, and what was assumed."""
    description: str
    """One line: what the vehicle is."""

    def vehicle(self) -> Vehicle:
        return self.make()


VEHICLE_PRESETS = {p.name: p for p in (
    VehiclePreset("h20-44", h20_44, TEESTA_PAPER,
                  "the paper's H20-44 half-car (2 axles, 4 DOF); the default"),
    VehiclePreset("hs20-44", hs20_44, hs20_44().citation,
                  "AASHTO HS20-44 tractor-semitrailer (3 axles, 6 DOF)"),
    VehiclePreset("hl93-truck", hl93_truck, hl93_truck().citation,
                  "AASHTO LRFD design truck (3 axles, 6 DOF)"),
    VehiclePreset("eu-5-axle", eu_5_axle, eu_5_axle().citation,
                  "European 40 t tractor-semitrailer, 2 + 3 axles (8 DOF)"),
)}
"""The vehicle presets by name; ``h20-44`` is the default vehicle."""


def vehicle_preset(name: str) -> Vehicle:
    """The vehicle of the preset ``name``; ValueError naming the allowed ones."""
    try:
        return VEHICLE_PRESETS[name].vehicle()
    except KeyError:
        raise ValueError(f"vehicle preset {name!r}: unknown; allowed: "
                         f"{', '.join(VEHICLE_PRESETS)}") from None


def preset_name(vehicle) -> str | None:
    """The name of the vehicle preset equal to ``vehicle``, or None."""
    for name in VEHICLE_PRESETS:
        if vehicle_preset(name) == vehicle:
            return name
    return None


def vehicle_label(vehicle) -> str:
    """What to call a vehicle in reports: its preset's name (``h20-44``, ...), else
    its model (``half-car``, ``planar``, ``sprung-mass``)."""
    return preset_name(vehicle) or vehicle.model


def teesta_bridge() -> Bridge:
    """One 50 m simply supported span of the Teesta Bridge (paper section 6.1)."""
    return Bridge(span=50.0, flexural_rigidity=6.96e10, mass_per_length=6818.5,
                  damping_ratio=0.05)


def teesta() -> Scenario:
    """Teesta Bridge + H20-44 half-car at 80 km/h on a smooth deck."""
    return Scenario(bridge=teesta_bridge(), vehicle=h20_44(), road=Road(),
                    run=Run(speed=80 * KMH))


TEESTA_DECK_CITATION = (
    "Teesta Bridge span (the paper of the teesta preset, section 6.1 and its "
    "description of the bridge): 50 m simple span, 5 pre-stressed I-girders, 200 mm "
    "cast-in-situ slab, deck width 12.11 m, two lanes, 5 % modal damping (cited). "
    "EI = 6.96e10 N m^2 and m = 6818.5 kg/m: the paper's 'bridge girder' of its "
    "single-lane model, taken here as one girder with its share of the slab (an "
    "interpretation: the paper does not say whether the values are per girder). "
    "Assumed: girder spacing 12.11 m / 5 = 2.422 m; slab E = 3.4e10 Pa, nu = 0.2 "
    "(G = 1.417e10 Pa), so slab EI = E t^3/12 = 2.267e7 N m^2/m and GJ = G t^3/6 = "
    "1.889e7 N m^2/m (Hambly's grillage analogy); girder St-Venant J = 0.05 m^4 "
    "(GJ = 7.08e8 N m^2); girder torsional mass m r^2 with r = 0.8 m (4364 kg m); "
    "lanes at y = -1.8 and +1.8 m (3.6 m lanes either side of the axis).")


def teesta_deck_bridge(elements: int = 40, modes: int = 20) -> Girder:
    """The Teesta Bridge span as a 5-girder grillage with two lanes
    (``TEESTA_DECK_CITATION`` says what is cited and what is assumed). 40 girder
    elements (1.25 m): the torsional mode, whose frequency converges like h^2 (linear
    torsion elements), is then within 0.05 % of the fine-mesh limit."""
    # the values of the citation, rounded as it states them
    girders = Girders(count=5, spacing=2.422, flexural_rigidity=6.96e10,
                      mass_per_length=6818.5, torsional_rigidity=7.08e8,
                      torsional_inertia=4364.0, slab_flexural_rigidity=2.267e7,
                      slab_torsional_rigidity=1.889e7, citation=TEESTA_DECK_CITATION)
    return Girder(spans=(50.0,), girders=girders, lanes=(Lane(-1.8), Lane(1.8)),
                  elements=elements, modes=modes, damping_ratio=0.05)


def teesta_deck() -> Scenario:
    """The Teesta deck + H20-44 half-car in lane 0 at 80 km/h on a smooth deck."""
    return Scenario(bridge=teesta_deck_bridge(), vehicle=h20_44(), road=Road(),
                    run=Run(speed=80 * KMH))


def continuous_3_bridge() -> Bridge:
    """A girder continuous over three spans of 30 + 40 + 30 m, pinned at the ends.

    Section (an assumption, stated): the prestressed-concrete I-girder section of
    the Teesta Bridge, EI = 6.96e10 N m^2 and m = 6818.5 kg/m, from the case-study
    paper "Dynamic Impact Factor Determination of an Existing Pre-stressed Concrete
    I-Girder Bridge Using Vehicle-Bridge Interaction Modelling" (2021, section 6.1;
    /work/shared/reference), applied to every span. That paper's bridge is a 50 m
    simple span; no published 30 + 40 + 30 m girder with both EI and m was found
    (Deng, He and Shao, "Dynamic Impact Factors for Shear and Bending Moment of
    Simply Supported and Continuous Concrete Girder Bridges", J. Bridge Eng.
    20(11), 04015005, ASCE 2015, studies such girders, but their sections were not
    available). 50 elements (2 m), 10 modes, 5 % damping as the Teesta preset."""
    return Girder(spans=(30.0, 40.0, 30.0), flexural_rigidity=6.96e10,
                  mass_per_length=6818.5, damping_ratio=0.05, elements=50, modes=10)


def continuous_3() -> Scenario:
    """continuous-3 girder + H20-44 half-car at 80 km/h on a smooth deck."""
    return Scenario(bridge=continuous_3_bridge(), vehicle=h20_44(), road=Road(),
                    run=Run(speed=80 * KMH))


PRESETS = {"teesta": teesta, "continuous-3": continuous_3, "teesta-deck": teesta_deck}


def preset(name: str) -> Scenario:
    try:
        return PRESETS[name]()
    except KeyError:
        raise ValueError(f"preset {name!r}: unknown; allowed: {', '.join(PRESETS)}") from None
