"""The interface of the four VBI FMUs (HalfCarVehicle, PlanarVehicle, ModalBridge,
RoadProfile): their variables, one source of truth for names, units, causalities
and value references (registration order).

Every FMU's variables are generated here from its build-time layout
(``fmus.layouts``): :func:`planar_vehicle_variables`, :func:`bridge_variables`,
:func:`road_variables` (the default builds, the published two-axle FMUs, are the
empty layouts; the HalfCarVehicle is the PlanarVehicle interface under the names
of ``layouts.HALF_CAR_NAMES``). The FMU classes register their variables from
them, the system plan and the SSP export take their connectors from them. Units
are SI; sign convention of ``docs/physics.md``, section 2: displacements positive
up, pitch positive nose-up, contact forces positive pushing the deck down, axle
positions measured along the road from the bridge's left support.

Dependencies (``depends``) are the *inputs* an output depends on algebraically at
one communication point (FMI 2.0 ModelStructure/Outputs): the contact forces on
the deck deflection and road elevation under the same wheel, the bridge deflection
under an axle on that axle's position, the road elevation on the axle position;
every other output is a state or a function of time only and depends on no input.

This module imports nothing but the standard library and ``fmus.layouts``, so it
can be packed into the FMUs and read by the master without loading any FMI package.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, replace

from .layouts import (DEFAULT_PLANAR_LAYOUT, HALF_CAR_NAMES, HALF_CAR_WHEELS, axle_port,
                      bridge_contact_points, checked_planar_layout, contact_point_names,
                      deck_rate_names, effect_output, planar_dof_names, planar_start_values,
                      road_point_names)

VEHICLE = "HalfCarVehicle"
BRIDGE = "ModalBridge"
ROAD = "RoadProfile"
FMU_NAMES = (VEHICLE, BRIDGE, ROAD)
"""Model identifiers (= FMU file stems)."""

MODULES = {VEHICLE: "vehicle_fmu", BRIDGE: "bridge_fmu", ROAD: "road_fmu"}
"""The module of ``fmus`` that defines each FMU's class."""

COMPONENTS = {"vehicle": VEHICLE, "bridge": BRIDGE, "road": ROAD}
"""Instance names used in the SSP and by the master -> model identifier."""


@dataclass(frozen=True)
class Variable:
    """One FMU variable.

    ``kind`` is the FMI causality (parameter, input, output); ``type`` the FMI type
    (Real, Integer, Boolean, String); ``unit`` the SI unit of a Real (``"1"`` for
    dimensionless); ``start`` the start value of parameters and inputs; ``depends``
    the input names an output depends on (see module docstring); ``nominal`` the
    declared order of magnitude of a Real (FMI ``nominal``; None: not declared).
    """

    name: str
    kind: str
    type: str
    unit: str | None
    description: str
    start: object = None
    depends: tuple[str, ...] = ()
    nominal: float | None = None


def _p(name, unit, description, start, type_="Real"):
    return Variable(name, "parameter", type_, unit if type_ == "Real" else None,
                    description, start)


def _i(name, unit, description):
    return Variable(name, "input", "Real", unit, description, 0.0)


def _o(name, unit, description, depends=()):
    return Variable(name, "output", "Real", unit, description, None, tuple(depends))


_NEWMARK = (
    _p("beta", "1", "Newmark beta (1/4 with gamma 1/2: average acceleration)", 0.25),
    _p("gamma", "1", "Newmark gamma", 0.5),
    _p("substeps", None, "Newmark steps per communication step (inputs linearly "
       "interpolated across the step)", 1, "Integer"),
)
_SPEED = _p("speed", "m/s", "Vehicle speed v (constant)", 80 / 3.6)
_START = _p("initial_front_axle_position", "m", "Front axle position at the start time "
            "(the road's approach: -approach)", -50.0)
_UNILATERAL = ("Tyres that push and never pull: a wheel whose contact force reaches 0 "
               "leaves the road (force 0, its axle flies) until it touches down, the "
               "switch located within the (sub)step on the interpolated inputs; false: "
               "linear tyres (the paper's; a negative force is reported)")


# Start values are the H20-44 half-car and the Teesta bridge (presets.teesta()).
BRIDGE_PARAMETERS = (
    _p("span", "m", "Span length L", 50.0),
    _p("flexural_rigidity", "N.m2", "Flexural rigidity EI", 6.96e10),
    _p("mass_per_length", "kg/m", "Mass per unit length m", 6818.5),
    _p("damping_ratio", "1", "Modal damping ratio, every mode", 0.05),
    _p("elements", None, "Number of Hermite beam elements", 40, "Integer"),
    _p("modes", None, "Number of modes kept", 10, "Integer"),
    _p("condense_rotations", None, "Modes from the statically condensed "
       "eigenproblem (paper eqs. 15-17)", False, "Boolean"),
)
"""Every parameter a ModalBridge may have; a build declares those its layout
leaves settable (:func:`bridge_variables`)."""

ROAD_PARAMETERS = (
    _p("road_class", None, "none, ISO 8608 class A..H (geometric mean) or "
       "boundary A-B..G-H", "none", "String"),
    _p("seed", None, "Seed of the phase generator", 0, "Integer"),
    _p("approach", "m", "Approach length before the span (does not change the "
       "elevation; the vehicle starts at -approach)", 50.0),
    _p("wavenumber_min", "1/m", "Lowest spatial frequency of the sum [cycle/m]", 0.01),
    _p("wavenumber_max", "1/m", "Highest spatial frequency of the sum [cycle/m]", 3.0),
    _p("sample_spacing", "m", "Sample spacing of the profile", 0.02),
    _p("profile", None, "CSV file of a measured profile (x [m], elevation [m]); "
       "relative paths are resolved in the FMU's resources; empty: random profile",
       "", "String"),
)
"""The parameters of every RoadProfile build."""


def _point_label(layout: dict, k: int) -> str:
    return f"the {HALF_CAR_WHEELS[k - 1]} axle" if not layout else f"contact point {k}"


BRIDGE_RESOURCE = "bridge.json"
"""Resource file of a ModalBridge built from a layout: the bridge definition."""
MODES_RESOURCE = "modes.csv"
"""Resource file of a ModalBridge built from imported modes: the modes file."""

_SIMPLE_SPAN = tuple(v.name for v in BRIDGE_PARAMETERS)
"""Parameters of the default build: the simple span of constant section is
defined by them."""
_BEAM_SCALARS = ("damping_ratio", "elements", "modes", "condense_rotations")
"""Parameters of a layout-built beam bridge that stay settable (scalars)."""
_IMPORTED_SCALARS = ("modes",)
"""Parameters of a layout-built bridge of imported modes (the damping ratios are
the file's; there is no beam mesh)."""
EFFECT_FMI_UNITS = {"deflection": "m", "moment": "N.m", "reaction": "N"}
"""FMI unit of each load effect (``vbi_cosim.core.load_effects.EFFECT_UNITS``)."""
_EFFECT_WORDS = {"deflection": "Deflection (up +)", "moment": "Bending moment (sagging +)",
                 "reaction": "Support reaction (up +)"}


def bridge_variables(layout: dict) -> tuple[Variable, ...]:
    """The variables of a ModalBridge built with ``layout`` (``fmus.specs.bridge_spec``);
    an empty layout: the default build, the simple span with the front and rear
    axle (``BRIDGE_VARIABLES``).

    Layout keys: ``contact_points`` N; ``imported_modes`` (true: the modes of
    ``resources/modes.csv``); ``corrected`` (the load effects carry the
    mode-acceleration correction); ``points``: [{name, x, effects}] of
    ``load_effects``; ``nominal``: {effect: declared magnitude}; ``summary``
    (text). Variables, in order: the parameters (default build: the span's, then
    damping_ratio, elements, modes, condense_rotations; beam: those four; imported
    modes: modes) and the Newmark ones; the position inputs of the contact points
    (:func:`contact_point_names`), then their force inputs; outputs the
    deflection under each point, then ``{point}_{effect}`` of each output point,
    then ``midspan_deflection``, then the deck rates (:func:`deck_rate_outputs`).
    Raises ValueError naming a bad layout value.
    """
    n = bridge_contact_points(layout)
    if not layout:
        out = list(BRIDGE_PARAMETERS)
    else:
        scalars = _IMPORTED_SCALARS if layout.get("imported_modes") else _BEAM_SCALARS
        fixed = " (the bridge itself is fixed at build time: resources/" \
            f"{BRIDGE_RESOURCE})"
        out = [_p(v.name, v.unit, v.description + (fixed if v.name == "modes" else ""),
                  v.start, v.type)
               for v in BRIDGE_PARAMETERS if v.name in scalars]
    out += _NEWMARK
    names = [contact_point_names(layout, k) for k in range(1, n + 1)]
    positions = [position for position, _, _ in names]
    forces = [force for _, force, _ in names]
    out += [_i(name, "m", f"Position of {_point_label(layout, k)} from the left end of "
               "the deck") for k, name in enumerate(positions, start=1)]
    out += [_i(name, "N", f"Force of {_point_label(layout, k)} on the deck (+ pushes down)")
            for k, name in enumerate(forces, start=1)]
    out += [_o(deflection, "m", f"Deck deflection under {_point_label(layout, k)} "
               "(up +; 0 off the deck; modal sum)", (positions[k - 1],))
            for k, (_, _, deflection) in enumerate(names, start=1)]
    corrected = bool(layout.get("corrected"))
    method = ("mode-acceleration corrected: exact static part of the FE girder plus the "
              "modal dynamic remainder" if corrected else "plain modal sum")
    depends = tuple(positions + forces) if corrected else ()
    for point in layout.get("points", ()):
        for effect in point["effects"]:
            if effect not in EFFECT_FMI_UNITS:
                raise ValueError(f"ModalBridge layout: effect {effect!r} at "
                                 f"{point['name']!r}: expected one of "
                                 f"{', '.join(EFFECT_FMI_UNITS)}")
            nominal = layout.get("nominal", {}).get(effect)
            out.append(Variable(effect_output(point["name"], effect), "output", "Real",
                                EFFECT_FMI_UNITS[effect],
                                f"{_EFFECT_WORDS[effect]} at {point['name']} (x = "
                                f"{float(point['x']):g} m; {method})", None, depends,
                                None if nominal is None else float(nominal)))
    where = f", x = {float(layout['reference_midspan']):g} m" \
        if "reference_midspan" in layout else ""
    out.append(_o("midspan_deflection", "m", "Deck deflection at the middle of the "
                  f"longest span (Bridge.reference_midspan{where}; up +; modal sum)"))
    out += deck_rate_outputs(layout)
    names = [v.name for v in out]
    if len(set(names)) != len(names):
        raise ValueError("ModalBridge layout: two variables named alike in "
                         f"{sorted(n for n in names if names.count(n) > 1)!r}")
    return tuple(out)


UNITS = {
    # name: SI base-unit exponents
    "1": {},
    "m": {"m": 1},
    "s": {"s": 1},
    "kg": {"kg": 1},
    "rad": {"rad": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "kg.m2": {"kg": 1, "m": 2},
    "kg/m": {"kg": 1, "m": -1},
    "N/m": {"kg": 1, "s": -2},
    "N.s/m": {"kg": 1, "s": -1},
    "N.m2": {"kg": 1, "m": 3, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "1/m": {"m": -1},
}
"""Every unit the FMUs use, as FMI 2.0 BaseUnit exponents."""


def variable(fmu: str, name: str) -> Variable:
    """The variable ``name`` of FMU ``fmu`` (KeyError naming both if absent)."""
    for v in VARIABLES[fmu]:
        if v.name == name:
            return v
    raise KeyError(f"{fmu} has no variable {name!r}")


def names(fmu: str, kind: str) -> tuple[str, ...]:
    """Names of the parameters, inputs or outputs of ``fmu``, in registration order."""
    return tuple(v.name for v in VARIABLES[fmu] if v.kind == kind)


# ------------------------------------------------------ PlanarVehicle (any vehicle)
PLANAR_VEHICLE = "PlanarVehicle"
PLANAR_VEHICLE_MODULE = "planar_vehicle_fmu"
"""Model identifier and ``fmus`` module of the vehicle FMU for any planar vehicle."""



def planar_vehicle_variables(layout=None) -> tuple[Variable, ...]:
    """The variables of the PlanarVehicle FMU of ``layout`` (``checked_planar_layout``),
    in registration order: parameters, then per axle i (1-based, front to rear) its
    inputs and outputs, then the DOFs and the body acceleration."""
    layout = checked_planar_layout(layout)
    per_body = layout["axles_per_body"]
    start = planar_start_values(per_body)
    n_axles = sum(per_body)
    out = []
    for b in range(1, len(per_body) + 1):
        role = "" if len(per_body) == 1 else (" (tractor)" if b == 1 else " (semitrailer)")
        out += [_p(f"body{b}_mass", "kg", f"Sprung mass of body {b}{role}", start[f"body{b}_mass"]),
                _p(f"body{b}_pitch_inertia", "kg.m2", f"Pitch moment of inertia of body {b} "
                   "about its centre of mass", start[f"body{b}_pitch_inertia"])]
    i = 0
    for b, n in enumerate(per_body, start=1):
        for _ in range(n):
            i += 1
            a = f"axle{i}"
            out += [
                _p(f"{a}_position_on_body", "m", f"Axle {i} (body {b}) ahead (+) of its "
                   "body's centre of mass (behind: negative; params.Axle.position)",
                   start[f"{a}_position_on_body"]),
                _p(f"{a}_mass", "kg", f"Unsprung mass of axle {i}", start[f"{a}_mass"]),
                _p(f"{a}_suspension_stiffness", "N/m", f"Suspension spring of axle {i}",
                   start[f"{a}_suspension_stiffness"]),
                _p(f"{a}_suspension_damping", "N.s/m", f"Suspension dashpot of axle {i}",
                   start[f"{a}_suspension_damping"]),
                _p(f"{a}_tyre_stiffness", "N/m", f"Tyre spring of axle {i}",
                   start[f"{a}_tyre_stiffness"]),
                _p(f"{a}_tyre_damping", "N.s/m", f"Tyre dashpot of axle {i}"
                   + ("" if layout["contact_rates"] else " (must be 0: this FMU was built "
                      "without the rate inputs a tyre dashpot needs)"),
                   start[f"{a}_tyre_damping"])]
    if len(per_body) == 2:
        out += [_p("pin_tractor", "m", "Fifth-wheel pin ahead (+) of the tractor's centre "
                   "of mass", start["pin_tractor"]),
                _p("pin_trailer", "m", "Fifth-wheel pin ahead (+) of the semitrailer's "
                   "centre of mass", start["pin_trailer"])]
    out += [_SPEED,
            _p("direction", None, "Travel direction: +1 toward +x, -1 toward -x (axle i "
               "at x_1 - direction offset_i)", 1, "Integer"),
            _START, *_NEWMARK,
            _p("unilateral_contact", None, _UNILATERAL, True, "Boolean")]
    for i in range(1, n_axles + 1):
        port = functools.partial(axle_port, i)
        inputs = [_i(port("deck_deflection"), "m", f"Deck deflection under axle {i} (up +)"),
                  _i(port("road_elevation"), "m", f"Road elevation under axle {i} (up +)")]
        if layout["contact_rates"]:
            inputs += [_i(port("deck_deflection_rate"), "m/s", "Time rate dw/dt of the deck "
                          f"deflection at the point under axle {i} (the point held fixed)"),
                       _i(port("deck_slope"), "1", "Slope dw/dx of the deflected deck under "
                          f"axle {i}"),
                       _i(port("road_slope"), "1", f"Slope dr/dx of the road under axle {i}")]
        out += inputs
        out += [_o(port("position"), "m", f"Axle {i} position along the road"),
                _o(port("contact_force"), "N", f"Tyre force of axle {i} on the deck (+ pushes "
                   "down): W + k_t (y_c - y_t) + c_t (y_c' - y_t'), y_c = deck deflection + "
                   "road elevation, y_c' = dw/dt + direction speed (dw/dx + dr/dx); 0 "
                   "while airborne", tuple(v.name for v in inputs)),
                _o(port("contact"), "1", f"1 while axle {i}'s tyre is on the road or deck, "
                   "0 while airborne")]
    for name in planar_dof_names(layout):
        if name.startswith("y_t"):
            out.append(_o(name, "m", f"Hop of axle {name[3:]} from static equilibrium (up +)"))
        elif name == "y_s":
            out.append(_o(name, "m", "Bounce of body 1 from static equilibrium (up +)"))
        else:
            body = 1 if name == "theta" else 2
            out.append(_o(name, "rad", f"Pitch of body {body} from static equilibrium "
                          "(nose-up +)"))
    out.append(_o("body_acceleration", "m/s2", "Vertical acceleration of body 1, "
                  "d2 y_s / dt2 (up +)"))
    return tuple(out)


# ------------------------------------- rates under the contact points (tyre dashpots)
def deck_rate_outputs(layout: dict) -> tuple[Variable, ...]:
    """The outputs a layout-built ModalBridge adds when its layout has
    ``contact_rates`` true, after all others: ``p{k}_deflection_rate`` (dw/dt at
    the point held fixed) for k = 1..N, then ``p{k}_slope`` (dw/dx). A vehicle with
    tyre dashpots needs them: the rate of the deck under a wheel moving at signed
    speed s is dw/dt + s dw/dx. Empty without ``contact_rates``."""
    if not layout.get("contact_rates"):
        return ()
    n = layout["contact_points"]
    positions = [contact_point_names(layout, k)[0] for k in range(1, n + 1)]
    return tuple(
        [_o(deck_rate_names(k)[0], "m/s", f"Time rate dw/dt of the deck deflection at "
            f"contact point {k}, the point held fixed (0 off the deck)", (positions[k - 1],))
         for k in range(1, n + 1)]
        + [_o(deck_rate_names(k)[1], "1", f"Slope dw/dx of the deflected deck at contact "
              f"point {k} (0 off the deck)", (positions[k - 1],)) for k in range(1, n + 1)])


# ----------------------------------------------------- RoadProfile with N points
def road_variables(layout=None) -> tuple[Variable, ...]:
    """The variables of the RoadProfile FMU of ``layout``; empty: the default build
    (``ROAD_VARIABLES``), the front and the rear axle without slopes. Layout keys:
    ``points`` N >= 1, ``slopes`` (bool). Then: the road parameters, the position
    inputs of the points (:func:`road_point_names`), their elevation outputs and,
    with ``slopes``, their slope outputs (dr/dx, what a tyre dashpot needs).
    ValueError naming a bad layout value."""
    layout = layout or {}
    if layout:
        unknown = sorted(set(layout) - {"points", "slopes"})
        n = layout.get("points")
        if unknown or not isinstance(n, int) or isinstance(n, bool) or n < 1 \
                or not isinstance(layout.get("slopes", False), bool):
            raise ValueError(f"RoadProfile layout {layout!r}: expected points (an "
                             "integer >= 1) and slopes (true or false)")
    else:
        n = len(HALF_CAR_WHEELS)
    names = [road_point_names(layout, k) for k in range(1, n + 1)]
    label = {k: f"the {HALF_CAR_WHEELS[k - 1]} axle" if not layout else f"point {k}"
             for k in range(1, n + 1)}
    out = list(ROAD_PARAMETERS)
    out += [_i(position, "m", f"Position of {label[k]} along the road (x = 0 at the "
               "bridge's left support)") for k, (position, _, _) in enumerate(names, start=1)]
    out += [_o(elevation, "m", f"Road elevation under {label[k]} (up +)", (position,))
            for k, (position, elevation, _) in enumerate(names, start=1)]
    if layout.get("slopes"):
        out += [_o(slope, "1", f"Road slope dr/dx under {label[k]} (of the linearly "
                   "interpolated samples)", (position,))
                for k, (position, _, slope) in enumerate(names, start=1)]
    return tuple(out)


# --------------------------------------- the default builds: the published names
def _front_rear(text: str) -> str:
    for k, wheel in enumerate(HALF_CAR_WHEELS, start=1):
        text = text.replace(f"axle {k}", f"the {wheel} axle").replace(
            f"Axle {k}", f"The {wheel} axle")
    return text


def half_car_variables() -> tuple[Variable, ...]:
    """The variables of the HalfCarVehicle FMU: those of
    ``planar_vehicle_variables(DEFAULT_PLANAR_LAYOUT)`` renamed by
    ``HALF_CAR_NAMES`` (units, kinds, dependencies and start values from there)."""
    planar = {v.name: v for v in planar_vehicle_variables(DEFAULT_PLANAR_LAYOUT)}
    rename = {generic: published for published, generic, _ in HALF_CAR_NAMES}
    out = []
    for published, generic, change in HALF_CAR_NAMES:
        v = planar[generic]
        fields = {"name": published, "depends": tuple(rename[d] for d in v.depends),
                  "description": change.get("description", _front_rear(v.description))}
        if change.get("negated"):
            fields["start"] = -v.start
        if "start" in change:
            fields["start"] = change["start"]
        out.append(replace(v, **fields))
    return tuple(out)


VEHICLE_VARIABLES = half_car_variables()
"""The HalfCarVehicle FMU's variables (published names)."""
BRIDGE_VARIABLES = bridge_variables({})
"""The default ModalBridge build's variables (published names)."""
ROAD_VARIABLES = road_variables({})
"""The default RoadProfile build's variables (published names)."""
VARIABLES = {VEHICLE: VEHICLE_VARIABLES, BRIDGE: BRIDGE_VARIABLES, ROAD: ROAD_VARIABLES}


