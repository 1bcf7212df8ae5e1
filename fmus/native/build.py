"""Build native FMUs: the model data from the Python core, the kernel compiled once.

A native FMU is the generic C kernel of ``sources/`` (compiled once per FMI
version and cached, see :func:`kernel_library`) plus ``resources/vbi_native.dat``,
which this module writes from the core: the vehicle's M, C, K and tyre data
(``vehicle.vehicle_model``), the bridge's modal data, nodal mode tables, static
influence (adjoint) tables and modal effect rows (``modal.modal_basis``,
``load_effects.load_effects``), the road's samples (``road.road_profile``). The
variables -- names, value references, units, causalities, variabilities, start
values and declared dependencies -- are the pythonfmu twin's, from the same
``fmus.interface`` tables, so the modelDescription is derived, not written by
hand; an FMI 3.0 FMU adds the independent variable ``time`` after them.

What a host may set and what is fixed: the run's settings (speed, direction,
initial position, beta, gamma, substeps, unilateral contact) take effect; every
other parameter (masses, stiffnesses, the bridge, the road) is baked into the
data, and the FMU refuses, at exitInitializationMode and naming it, a value other
than the one it was built with (rebuild for it). Numbers are written as the
16-hex-digit IEEE-754 bits of each double, so the kernel reads them exactly and
independently of the host's locale.

The GUID is derived from a SHA-256 over the kernel sources, the FMI version and
every file the FMU carries besides its binary, so equal inputs give equal FMUs.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from .. import interface, layouts

SOURCES = Path(__file__).resolve().parent / "sources"
SOURCE_FILES = ("vbi_model.h", "vbi_model.c", "fmi2Functions.c", "fmi3Functions.c")
DATA_FILE = "vbi_native.dat"
PLATFORM = {"2": "linux64", "3": "x86_64-linux"}
"""Binary folder of each FMI version for the Linux x86-64 build made here."""
DEFAULT_STEP = 1e-3
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)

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


class CompilerMissing(RuntimeError):
    """No C compiler to build the kernel with."""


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


# ------------------------------------------------------------ model data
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


# ------------------------------------------------------------ modelDescription
def _fmt(x) -> str:
    return repr(float(x))


def _start_attr(v, value) -> str:
    if v.type == "Real":
        return f' start="{_fmt(value)}"'
    if v.type == "Integer":
        return f' start="{int(value)}"'
    if v.type == "Boolean":
        return f' start="{"true" if value else "false"}"'
    return f" start={quoteattr(str(value))}"


def model_description(native: NativeModel, fmi_version: str, guid: str) -> str:
    """The modelDescription.xml of ``native`` for FMI ``fmi_version`` "2" or "3"."""
    variables = native.variables
    index = {v.name: i + 1 for i, v in enumerate(variables)}
    baked = [v.name for v in variables if v.kind == "parameter"
             and native.roles[v.name][0] == R_BAKED]
    description = (f"{native.description} Parameters fixed at build time (a host may set "
                   f"them only to their start values; for others rebuild: {REBUILD}): "
                   f"{', '.join(baked) or 'none'}. " + _INPUT_TIMING + " Native: compiled C, "
                   "no Python in the host process.")
    units = sorted({v.unit for v in variables if v.type == "Real" and v.unit}
                   | ({"s"} if fmi_version == "3" else set()))
    out = ['<?xml version="1.0" encoding="UTF-8"?>']
    common = (f'modelName="{native.model}" description={quoteattr(description)} '
              f'author="vbi-cosim" version="0.1.0" license="MIT" '
              f'generationTool="vbi-cosim native kernel" variableNamingConvention="structured"')
    sources = "".join(f'\n\t\t\t<File name="{f}"/>' for f in SOURCE_FILES
                      if f.endswith(".c") and (f.startswith("vbi") or f.startswith(f"fmi{fmi_version}")))
    if fmi_version == "2":
        out.append(f'<fmiModelDescription fmiVersion="2.0" {common} guid="{guid}" '
                   'numberOfEventIndicators="0">')
        out.append(f'\t<CoSimulation modelIdentifier="{native.model}" needsExecutionTool="false" '
                   'canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" '
                   'maxOutputDerivativeOrder="0" canRunAsynchronuously="false" '
                   'canBeInstantiatedOnlyOncePerProcess="false" '
                   'canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" '
                   'canSerializeFMUstate="true" providesDirectionalDerivative="false">'
                   f'\n\t\t<SourceFiles>{sources.replace(chr(9) * 3, chr(9) * 3)}\n\t\t</SourceFiles>'
                   '\n\t</CoSimulation>')
    else:
        out.append(f'<fmiModelDescription fmiVersion="3.0" {common} '
                   f'instantiationToken="{guid}">')
        out.append(f'\t<CoSimulation modelIdentifier="{native.model}" needsExecutionTool="false" '
                   'canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" '
                   'canSerializeFMUState="true" providesDirectionalDerivatives="false" '
                   'providesAdjointDerivatives="false" providesIntermediateUpdate="false" '
                   'canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" '
                   'canBeInstantiatedOnlyOncePerProcess="false" maxOutputDerivativeOrder="0"/>')
    out.append("\t<UnitDefinitions>")
    for unit in units:
        exps = " ".join(f'{k}="{e}"' for k, e in interface.UNITS[unit].items())
        out.append(f'\t\t<Unit name="{unit}">\n\t\t\t<BaseUnit{" " + exps if exps else ""}/>'
                   "\n\t\t</Unit>")
    out.append("\t</UnitDefinitions>")
    if fmi_version == "2":
        out.append("\t<LogCategories>\n\t\t<Category name=\"logStatusError\"/>\n\t\t"
                   "<Category name=\"logAll\"/>\n\t</LogCategories>")
    else:
        out.append("\t<LogCategories>\n\t\t<Category name=\"logStatusError\"/>\n\t\t"
                   "<Category name=\"logAll\"/>\n\t</LogCategories>")
    out.append(f'\t<DefaultExperiment startTime="0.0" stopTime="5.0" stepSize="{DEFAULT_STEP!r}"/>')
    out.append("\t<ModelVariables>")
    for vr, v in enumerate(variables):
        variability = "fixed" if v.kind == "parameter" else (
            "continuous" if v.type == "Real" else "discrete")
        start = _start_attr(v, native.start[v.name]) if v.kind != "output" else ""
        unit = f' unit="{v.unit}"' if v.type == "Real" and v.unit else ""
        nominal = f' nominal="{_fmt(v.nominal)}"' if v.nominal is not None else ""
        head = (f'name="{v.name}" valueReference="{vr}" description={quoteattr(v.description)} '
                f'causality="{v.kind}" variability="{variability}"')
        if fmi_version == "2":
            out.append(f"\t\t<ScalarVariable {head}>\n\t\t\t<{v.type}{start}{unit}{nominal}/>"
                       "\n\t\t</ScalarVariable>")
        else:
            tag = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean",
                   "String": "String"}[v.type]
            if v.type == "String" and start:
                out.append(f"\t\t<String {head}>\n\t\t\t<Start value={quoteattr(str(native.start[v.name]))}/>"
                           "\n\t\t</String>")
            else:
                out.append(f"\t\t<{tag} {head}{start}{unit}{nominal}/>")
    if fmi_version == "3":
        out.append(f'\t\t<Float64 name="time" valueReference="{len(variables)}" '
                   'causality="independent" variability="continuous" unit="s" '
                   'description="Simulation time"/>')
    out.append("\t</ModelVariables>")
    out.append("\t<ModelStructure>")
    outputs = [v for v in variables if v.kind == "output"]
    parameters = [index[v.name] for v in variables if v.kind == "parameter"]
    for v in outputs:
        deps = sorted(index[d] for d in v.depends)
        if fmi_version == "2":
            out.append(_unknown2("Unknown", index[v.name], deps))
        else:
            out.append(_unknown3("Output", index[v.name] - 1, [d - 1 for d in deps]))
    if fmi_version == "2":
        out.append("\t\t</Outputs>\n\t\t<InitialUnknowns>")
        for v in outputs:
            deps = sorted(parameters + [index[d] for d in v.depends])
            out.append(_unknown2("Unknown", index[v.name], deps))
        out.append("\t\t</InitialUnknowns>")
        out.insert(out.index("\t<ModelStructure>") + 1, "\t\t<Outputs>")
    else:
        for v in outputs:
            deps = sorted(parameters + [index[d] for d in v.depends])
            out.append(_unknown3("InitialUnknown", index[v.name] - 1, [d - 1 for d in deps]))
    out.append("\t</ModelStructure>")
    out.append("</fmiModelDescription>")
    return "\n".join(out) + "\n"


def _unknown2(tag, i, deps) -> str:
    kinds = f' dependenciesKind="{" ".join("dependent" for _ in deps)}"' if deps else ""
    return f'\t\t\t<{tag} index="{i}" dependencies="{" ".join(map(str, deps))}"{kinds}/>'


def _unknown3(tag, vr, deps) -> str:
    kinds = f' dependenciesKind="{" ".join("dependent" for _ in deps)}"' if deps else ""
    return f'\t\t<{tag} valueReference="{vr}" dependencies="{" ".join(map(str, deps))}"{kinds}/>'


_INPUT_TIMING = ("Inputs set before DoStep(t, h) act as their values at t + h (with "
                 "substeps > 1, interpolated linearly from those at t).")


def build_description() -> str:
    """sources/buildDescription.xml of an FMI 3.0 FMU."""
    files = "".join(f'\n\t\t\t<SourceFile name="{f}"/>' for f in ("vbi_model.c", "fmi3Functions.c"))
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<fmiBuildDescription fmiVersion="3.0">\n'
            '\t<BuildConfiguration modelIdentifier="{model}">\n\t\t<SourceFileSet language="C99">'
            f'{files}\n\t\t</SourceFileSet>\n\t\t<Library name="m"/>\n'
            '\t</BuildConfiguration>\n</fmiBuildDescription>\n')


# ------------------------------------------------------------ the kernel binary
def sources_digest() -> str:
    h = hashlib.sha256(b"vbi-native kernel 1\0")
    for name in SOURCE_FILES:
        h.update(name.encode() + b"\0" + (SOURCES / name).read_bytes() + b"\0")
    return h.hexdigest()


def fmi_headers() -> Path:
    """The folder of the FMI 2.0 and 3.0 headers (those fmpy ships)."""
    import fmpy
    folder = Path(fmpy.__file__).resolve().parent / "c-code"
    if not (folder / "fmi2Functions.h").is_file() or not (folder / "fmi3Functions.h").is_file():
        raise RuntimeError(f"no FMI headers in {folder}: reinstall fmpy")
    return folder


def compiler() -> str:
    """The C compiler ($CC, else cc or gcc); CompilerMissing saying what to install."""
    for name in (os.environ.get("CC"), "cc", "gcc"):
        if name and shutil.which(name):
            return shutil.which(name)
    raise CompilerMissing("native FMUs need a C compiler once, to build their kernel: "
                          "install gcc (e.g. apt-get install gcc) or set CC")


def kernel_library(fmi_version: str) -> Path:
    """The kernel's shared library for FMI ``fmi_version`` ("2" or "3"), compiled
    from ``sources/`` at its first use and cached under ``fmus.build.cache_root()``
    by the sources' digest and the platform (a cache shared between machines
    keeps one per platform); every native FMU of that version carries a copy."""
    from ..build import cache_root
    if fmi_version not in PLATFORM:
        raise ValueError(f"fmi_version {fmi_version!r}: expected '2' or '3'")
    import platform
    if not (sys.platform.startswith("linux") and platform.machine() in ("x86_64", "AMD64")):
        raise RuntimeError("native FMUs are built with their binary on Linux x86-64 only; on "
                           f"{sys.platform} {platform.machine()} compile a built FMU's sources/ "
                           "(fmpy.build.build_platform_binary)")
    key = hashlib.sha256(f"{sources_digest()}\0{sys.platform}\0{platform.machine()}".encode())
    folder = cache_root() / "native-kernel" / key.hexdigest()[:16]   # one per platform too
    library = folder / f"fmi{fmi_version}.so"
    if library.is_file():
        return library
    cc = compiler()
    folder.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".kernel-", suffix=".so", dir=folder)
    os.close(fd)
    command = [cc, "-std=c99", "-O2", "-fPIC", "-shared", "-fvisibility=default",
               f"-I{fmi_headers()}", str(SOURCES / "vbi_model.c"),
               str(SOURCES / f"fmi{fmi_version}Functions.c"), "-o", tmp, "-lm"]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        os.unlink(tmp)
        raise RuntimeError(f"compiling the native kernel failed: {' '.join(command)}\n"
                           f"{done.stderr.strip()}")
    os.replace(tmp, library)
    return library


# ------------------------------------------------------------ the FMU
def guid_of(digest: str) -> str:
    from ..build import guid_of as twin_guid
    return twin_guid(digest)


def fmu_entries(native: NativeModel, fmi_version: str) -> dict[str, bytes]:
    """{archive name: bytes} of the FMU without its binary, the GUID set."""
    data = model_data(native)
    sources = {f"sources/{name}": (SOURCES / name).read_bytes() for name in SOURCE_FILES
               if name.endswith(".h") or name == "vbi_model.c"
               or name == f"fmi{fmi_version}Functions.c"}
    if fmi_version == "3":
        sources["sources/buildDescription.xml"] = build_description().replace(
            "{model}", native.model).encode()
    h = hashlib.sha256(f"{sources_digest()}\0fmi{fmi_version}\0{native.model}\0".encode())
    h.update(data)
    h.update(model_description(native, fmi_version, "{}").encode())
    guid = guid_of(h.hexdigest())
    # the kernel refuses a host's GUID other than the one written with its data
    data = data.replace(b"\nend\n", f"\ntoken {guid}\nend\n".encode())
    entries = {"modelDescription.xml": model_description(native, fmi_version, guid).encode(),
               f"resources/{DATA_FILE}": data, **sources}
    return entries


def write_fmu(native: NativeModel, out_dir, fmi_version: str = "2") -> Path:
    """Write ``<out_dir>/<native.name>.fmu`` (FMI ``fmi_version`` "2" or "3") and
    return its path: the data, the modelDescription, the sources and the cached
    kernel binary (:func:`kernel_library`) as ``binaries/<platform>/<model>.so``."""
    fmi_version = str(fmi_version)
    library = kernel_library(fmi_version)
    entries = fmu_entries(native, fmi_version)
    entries[f"binaries/{PLATFORM[fmi_version]}/{native.model}.so"] = library.read_bytes()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{native.name}.fmu"
    tmp = path.with_suffix(".writing")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, _ZIP_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = (0o755 if name.endswith(".so") else 0o644) << 16
            z.writestr(info, entries[name])
    os.replace(tmp, path)
    return path
