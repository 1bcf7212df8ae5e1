"""What a native FMU is made of: the model (``NativeModel``: its variables, the role
of each for the kernel, its start values) and the model data the Python core
computes for the kernel, ``resources/vbi_native.dat`` (:func:`model_data`): the
vehicle's M, C, K and tyre data (``vehicle.vehicle_model``), the bridge's modal
data, nodal mode tables, static influence (adjoint) tables and modal effect rows
(``modal.modal_basis``, ``load_effects.load_effects``), the road's samples
(``road.road_profile``). Numbers are written as the 16-hex-digit IEEE-754 bits of
each double, so the kernel reads them exactly and independently of the host's
locale. The variables are the pythonfmu twin's, from the same ``fmus.interface``
tables.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field

import numpy as np

from .. import interface, layouts

DATA_FILE = "vbi_native.dat"
DEFAULT_STEP = 1e-3

# kernel codes (sources/vbi_model.h)
VEHICLE, BRIDGE, ROAD = 1, 2, 3
_TYPES = {"Real": 0, "Integer": 1, "Boolean": 2, "String": 3}
_KINDS = {"parameter": 0, "input": 1, "output": 2}
(R_BAKED, R_SPEED, R_DIRECTION, R_X0, R_BETA, R_GAMMA, R_SUBSTEPS, R_UNILATERAL,
 R_IN_DECK, R_IN_ROAD, R_IN_DECK_RATE, R_IN_DECK_SLOPE, R_IN_ROAD_SLOPE,
 R_OUT_POSITION, R_OUT_FORCE, R_OUT_CONTACT, R_OUT_DOF, R_OUT_BODY_ACC,
 R_IN_POSITION, R_IN_FORCE, R_OUT_DEFLECTION, R_OUT_EFFECT, R_OUT_MIDSPAN,
 R_OUT_DECK_RATE, R_OUT_DECK_SLOPE, R_OUT_ELEVATION, R_OUT_SLOPE, R_DAMPING_RATIO) = range(28)
_RUN_ROLES = {"speed": R_SPEED, "direction": R_DIRECTION, "initial_front_axle_position": R_X0,
              "beta": R_BETA, "gamma": R_GAMMA, "substeps": R_SUBSTEPS,
              "unilateral_contact": R_UNILATERAL}
REBUILD = "vbi-cosim build-fmus --native --config FILE"


@dataclass(frozen=True)
class NativeModel:
    """One native FMU's content: model identifier, file stem, kernel kind, the
    variables (``interface.Variable``, registration order = value references),
    their start values (SI; baked parameters must keep them), the role of each
    variable for the kernel and the model arrays."""

    model: str
    name: str
    kind: int
    variables: tuple
    start: dict
    roles: dict
    arrays: dict
    description: str = ""
    scalars: tuple = field(default=())


def _planar_roles(variables, dof_names) -> dict:
    roles = {}
    for v in variables:
        n = v.name
        if v.kind == "parameter":
            roles[n] = (_RUN_ROLES.get(n, R_BAKED), 0)
        elif n.startswith("axle") and "_" in n:
            head, rest = n.split("_", 1)
            i = int(head[4:]) - 1
            roles[n] = ({"deck_deflection": R_IN_DECK, "road_elevation": R_IN_ROAD,
                         "deck_deflection_rate": R_IN_DECK_RATE, "deck_slope": R_IN_DECK_SLOPE,
                         "road_slope": R_IN_ROAD_SLOPE, "position": R_OUT_POSITION,
                         "contact_force": R_OUT_FORCE, "contact": R_OUT_CONTACT}[rest], i)
        elif n in dof_names:
            roles[n] = (R_OUT_DOF, dof_names.index(n))
        elif n == "body_acceleration":
            roles[n] = (R_OUT_BODY_ACC, 0)
        else:
            raise ValueError(f"native vehicle: no kernel role for variable {n!r}")
    return roles


def _half_car_roles(variables) -> dict:
    wheel = {"front": 0, "rear": 1}
    roles = {}
    for v in variables:
        n = v.name
        if v.kind == "parameter":
            roles[n] = (_RUN_ROLES.get(n, R_BAKED), 0)
        elif n.endswith("_deck_deflection"):
            roles[n] = (R_IN_DECK, wheel[n.split("_")[0]])
        elif n.endswith("_road_elevation"):
            roles[n] = (R_IN_ROAD, wheel[n.split("_")[0]])
        elif n.endswith("_axle_position"):
            roles[n] = (R_OUT_POSITION, wheel[n.split("_")[0]])
        elif n.endswith("_contact_force"):
            roles[n] = (R_OUT_FORCE, wheel[n.split("_")[0]])
        elif n in ("y_s", "theta", "y_t1", "y_t2"):
            roles[n] = (R_OUT_DOF, ("y_s", "theta", "y_t1", "y_t2").index(n))
        elif n == "body_acceleration":
            roles[n] = (R_OUT_BODY_ACC, 0)
        else:
            raise ValueError(f"native vehicle: no kernel role for variable {n!r}")
    return roles


def _vehicle_arrays(model) -> dict:
    return {"M": model.mass, "C": model.damping, "K": model.stiffness,
            "cdof": model.contact_dof, "kc": model.contact_stiffness,
            "cc": model.contact_damping, "W": model.static_loads, "offset": model.axle_offset}


def half_car_vehicle(car, start: dict, name: str | None = None) -> NativeModel:
    """The native HalfCarVehicle of a ``params.HalfCar`` (``interface.VEHICLE_VARIABLES``);
    ``start``: the FMU's parameter values (``parameters.scenario_parameters``)."""
    from vbi_cosim.core import vehicle as vehicle_module
    variables = interface.VEHICLE_VARIABLES
    model = vehicle_module.vehicle_model(car)
    arrays = _vehicle_arrays(model)
    arrays["halfcar"] = np.array([car.front_axle_distance, car.rear_axle_distance])
    return NativeModel(interface.VEHICLE, name or interface.VEHICLE, VEHICLE, variables,
                       _starts(variables, start), _half_car_roles(variables), arrays,
                       "Half-car vehicle (native kernel) for vehicle-bridge interaction.",
                       (model.n_dof, model.n_wheels, 0))


def planar_vehicle(vehicle, start: dict, name: str) -> NativeModel:
    """The native PlanarVehicle of a ``params.PlanarVehicle`` or ``HalfCar``
    (``interface.planar_vehicle_variables`` of its layout); ``start``: the FMU's
    parameter values (``system_plan.vehicle_parameters``)."""
    from vbi_cosim.core import vehicle as vehicle_module
    layout = layouts.planar_layout(vehicle)
    variables = interface.planar_vehicle_variables(layout)
    model = vehicle_module.vehicle_model(vehicle)
    dofs = list(layouts.planar_dof_names(layout))
    return NativeModel(interface.PLANAR_VEHICLE, name, VEHICLE, variables,
                       _starts(variables, start), _planar_roles(variables, dofs),
                       _vehicle_arrays(model),
                       "Planar vehicle (native kernel) for vehicle-bridge interaction.",
                       (model.n_dof, model.n_wheels, int(layout["contact_rates"])))


def modal_bridge(bridge, start: dict, layout: dict | None = None,
                 name: str | None = None) -> NativeModel:
    """The native ModalBridge of ``bridge`` (``params.Bridge`` or ``Girder``): the
    default build (``layout`` empty: two axles, a simple span) or a layout build
    (``fmus.build.bridge_layout``, optionally with ``contact_rates``); ``start``:
    its parameter values."""
    from vbi_cosim.core import load_effects, modal
    layout = layout or {}
    variables = interface.bridge_variables(layout)
    if not layout:
        from vbi_cosim.core import params
        bridge = params.Bridge(**{n: start.get(n, interface.variable(interface.BRIDGE, n).start)
                                  for n in ("span", "flexural_rigidity", "mass_per_length",
                                            "damping_ratio", "elements", "modes",
                                            "condense_rotations")})
    basis = modal.modal_basis(bridge)
    n_modes = basis.n_modes
    zeta = np.broadcast_to(np.asarray(basis.damping_ratio, dtype=float), (n_modes,))
    arrays = {"omega": basis.omega, "zeta": zeta, "nodal": basis.nodal,
              "midshape": np.asarray(basis.shapes(bridge.reference_midspan), dtype=float)}
    if basis.nodes is not None:
        arrays["nodes"] = basis.nodes
    roles, corrected, n_effects = {}, False, 0
    if layout:
        effects = load_effects.load_effects(bridge, basis)
        built = [(q["name"], e) for q in layout["points"] for e in q["effects"]]
        if list(effects.keys) != built:
            raise ValueError(f"the load effects of the bridge {list(effects.keys)!r} are not "
                             f"those of the layout {built!r}")
        corrected = bool(layout.get("corrected"))
        n_effects = len(built)
        arrays["modal"] = effects.modal
        if corrected:
            arrays.update(adjoint=effects.adjoint, own_element=effects.own_element,
                          own_dof=effects.own_dof, own_sign=effects.own_sign)
        effect_index = {layouts.effect_output(p, e): j for j, (p, e) in enumerate(built)}
        points = layout["contact_points"]
    else:
        effect_index, points = {}, 2
    wheel = {"front": 0, "rear": 1}
    # a beam's one damping ratio for every mode takes effect (the modes do not
    # depend on it); an imported basis has the file's ratios and no such parameter
    uniform_damping = np.ndim(basis.damping_ratio) == 0
    for v in variables:
        n = v.name
        if v.kind == "parameter":
            role = R_DAMPING_RATIO if n == "damping_ratio" and uniform_damping \
                else _RUN_ROLES.get(n, R_BAKED)
            roles[n] = (role, 0)
        elif n in effect_index:
            roles[n] = (R_OUT_EFFECT, effect_index[n])
        elif n == "midspan_deflection":
            roles[n] = (R_OUT_MIDSPAN, 0)
        elif n.split("_")[0] in wheel:
            i = wheel[n.split("_")[0]]
            roles[n] = ({"front_axle_position": R_IN_POSITION, "rear_axle_position": R_IN_POSITION,
                         "front_contact_force": R_IN_FORCE, "rear_contact_force": R_IN_FORCE,
                         "front_deflection": R_OUT_DEFLECTION,
                         "rear_deflection": R_OUT_DEFLECTION}[n], i)
        elif n.startswith("p") and "_" in n:
            head, rest = n.split("_", 1)
            roles[n] = ({"position": R_IN_POSITION, "contact_force": R_IN_FORCE,
                         "deflection": R_OUT_DEFLECTION, "deflection_rate": R_OUT_DECK_RATE,
                         "slope": R_OUT_DECK_SLOPE}[rest], int(head[1:]) - 1)
        else:
            raise ValueError(f"native bridge: no kernel role for variable {n!r}")
    scalars = (n_modes, basis.elements, int(basis.nodes is None), float(basis.span), points,
               n_effects, int(corrected))
    return NativeModel(interface.BRIDGE, name or interface.BRIDGE, BRIDGE, variables,
                       _starts(variables, start), roles, arrays,
                       "Modal Euler-Bernoulli bridge (native kernel): modes, shape and "
                       "load-effect tables fixed at build time.", scalars)


def road_profile_model(profile, start: dict, layout: dict | None = None,
                       name: str | None = None) -> NativeModel:
    """The native RoadProfile of a ``road.RoadProfile`` (its samples), default
    front/rear build or a layout build (``interface.road_variables``)."""
    variables = interface.road_variables(layout or {})
    grid = profile.grid
    arrays = {"xs": grid.x, "samples": grid.extend(profile.elevation_samples)}
    wheel = {"front": 0, "rear": 1}
    roles = {}
    for v in variables:
        n = v.name
        head, _, rest = n.partition("_")
        if v.kind == "parameter":
            roles[n] = (R_BAKED, 0)
        elif head in wheel:
            roles[n] = ({"axle_position": R_IN_POSITION, "elevation": R_OUT_ELEVATION}[rest],
                        wheel[head])
        else:
            roles[n] = ({"position": R_IN_POSITION, "elevation": R_OUT_ELEVATION,
                         "slope": R_OUT_SLOPE}[rest], int(head[1:]) - 1)
    period = -1.0 if profile.period is None else float(profile.period)
    return NativeModel(interface.ROAD, name or interface.ROAD, ROAD, variables,
                       _starts(variables, start), roles, arrays,
                       "Road elevation (native kernel): the profile's samples fixed at "
                       "build time, linear between them.", (period,))


def _starts(variables, start: dict) -> dict:
    names = {v.name for v in variables if v.kind != "output"}
    unknown = sorted(set(start) - names)
    if unknown:
        raise ValueError(f"native FMU: start value of {unknown[0]!r}, not a parameter or "
                         "input of this FMU")
    out = {}
    for v in variables:
        if v.kind == "output":
            continue
        value = start.get(v.name, v.start)
        if hasattr(value, "item") and not isinstance(value, str):
            value = value.item()
        out[v.name] = value
    return out


def _bits(x) -> str:
    return "%016x" % struct.unpack("<Q", struct.pack("<d", float(x)))[0]


def model_data(native: NativeModel) -> bytes:
    """The bytes of ``resources/vbi_native.dat`` (format: ``sources/vbi_model.c``)."""
    lines = ["vbi-native 1", f"kind {native.kind}", f"model {native.model}",
             f"variables {len(native.variables)}"]
    for vr, v in enumerate(native.variables):
        role, index = native.roles[v.name]
        value = native.start.get(v.name, 0.0) if v.kind != "output" else 0.0
        number = 0.0 if v.type == "String" else float(value)
        lines.append(f"var {vr} {_TYPES[v.type]} {_KINDS[v.kind]} {role} {index} {_bits(number)}")
        lines.append(f"name {vr} {v.name}")
        if v.type == "String":
            text = str(value)
            if "\n" in text or "\r" in text:
                raise ValueError(f"{v.name} = {text!r}: a line break cannot be packed")
            lines.append(f"string {vr} {text}")
    arrays = dict(native.arrays, scalars=np.asarray(native.scalars, dtype=float))
    for key, value in arrays.items():
        flat = np.asarray(value, dtype=float).ravel()   # row-major, as the kernel reads
        lines.append(f"array {key} {flat.size} " + " ".join(_bits(x) for x in flat))
    return ("\n".join(lines) + "\nend\n").encode()
