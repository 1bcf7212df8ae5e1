"""Shared machinery of the VBI FMUs (pythonfmu 0.7), used by composition.

pythonfmu 0.7's binary finds the slave class by scanning the entry script for a
class derived from ``Fmi2Slave`` (and mishandles references while doing so: see
``pythonfmu_binary``). Each FMU class derives from ``Fmi2Slave`` directly and gets
these functions attached by the class decorator :func:`fmu_class`; the FMU
supplies only three hooks that delegate to ``vbi_cosim``:

- ``_make_core(self) -> core``: validate the parameters (ValueError naming the
  field) and build the physics object from ``vbi_cosim``.
- ``_start_core(self, core, t0)``: the initial state from the inputs set in
  initialisation mode (the t0 values), initial accelerations from them.
- ``_step_core(self, core, t_next, fraction, dt)``: one Newmark step dt [s] of the
  core to ``t_next``, the inputs linearly interpolated to ``fraction`` of the
  communication step (1 = the values set before ``fmi2DoStep``, taken as those at
  t + h).

What this module adds to pythonfmu: SI UnitDefinitions and a unit on every Real,
ModelStructure Outputs with the dependencies of ``fmus.interface`` and
InitialUnknowns; get/set/serialise state (what evolves only: the inputs, the
time and the core's flat state array -- not its constant matrices; pickle, so a
rollback and a fresh instance reproduce a trajectory bit for bit); parameter
validation at ``fmi2ExitInitializationMode``; ``fmi2DoStep`` checks.

Vector access: ``get_real``/``set_real`` replace pythonfmu's per-variable
getter dispatch. Each FMU's ``_outputs(core)`` computes *all* its outputs at once,
in registration order; they are cached until an input, a parameter, the time or
the state changes, so one ``fmi2GetReal`` of every output is one evaluation.

Status codes (a pythonfmu 0.7 limitation): a Python exception becomes fmi2Fatal
(with our own error line logged first), ``do_step`` returning False becomes
fmi2Discard; fmi2Error cannot be returned from Python. Bad parameters therefore
fail ``fmi2ExitInitializationMode`` with fmi2Fatal and a log line naming the
parameter; a bad ``fmi2DoStep`` call returns fmi2Discard with an error log line and
leaves the FMU unchanged.
"""
from __future__ import annotations

import abc
import math
import pickle
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real, String

from . import interface, pythonfmu_binary
from .start_values import START

_TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}
_CAUSALITY = {"parameter": Fmi2Causality.parameter, "input": Fmi2Causality.input,
              "output": Fmi2Causality.output}
_CAST = {"Real": float, "Integer": int, "Boolean": bool, "String": str}
_STATE_VERSION = 2
DEFAULT_STEP = 1e-3
"""Default communication step [s] (the DefaultExperiment's); a different step
refactorises the Newmark matrices once."""

MODEL_OPTIONS = {
    "canHandleVariableCommunicationStepSize": "true",
    "canGetAndSetFMUstate": "true",
    "canSerializeFMUstate": "true",
    "canInterpolateInputs": "false",
    "canBeInstantiatedOnlyOncePerProcess": "false",
}


# --------------------------------------------------------------------------- setup
def register(slave, variables) -> None:
    """Register ``variables`` (``interface.Variable``) on ``slave``.

    Parameters and inputs live in ``slave._values``; outputs are computed all at
    once by ``slave._outputs(core)`` (see :func:`outputs`). Call from ``__init__``
    after ``super().__init__``.
    """
    pythonfmu_binary.release_state_before_exit(slave.resources, slave.modelName)
    slave._spec = tuple(variables)
    slave._values = {v.name: START.get(v.name, v.start) for v in slave._spec
                     if v.kind != "output"}
    slave._core = None
    slave._initialised = False
    slave._t0 = 0.0
    slave._time = 0.0
    slave._previous = None
    slave._cache = None                    # all outputs, until something changes
    slave._now = None                      # the input values, until one is set
    slave._derived = None                  # see derived()
    slave._n_out = sum(v.kind == "output" for v in slave._spec)
    outs = [(vr, v.type) for vr, v in enumerate(slave._spec) if v.kind == "output"]
    slave._output_vrs = ([vr for vr, _ in outs] if all(t == "Real" for _, t in outs)
                         else None)        # get_real's one-copy case: every output
    slave._input_names = tuple(v.name for v in slave._spec if v.kind == "input")
    slave._real_vr = {}       # vr -> (output index, None, "output") or (None, name, kind)
    n_out = 0
    for vr, v in enumerate(slave._spec):
        if v.type == "Real":
            if v.kind == "output":
                slave._real_vr[vr] = (n_out, None, "output")
            else:
                slave._real_vr[vr] = (None, v.name, v.kind)
        n_out += v.kind == "output"
    for v in slave._spec:
        kwargs = dict(causality=_CAUSALITY[v.kind], description=v.description)
        if v.kind == "parameter":
            kwargs["variability"] = Fmi2Variability.fixed
        elif v.type == "Real":
            kwargs["variability"] = Fmi2Variability.continuous
        else:
            kwargs["variability"] = Fmi2Variability.discrete
        if v.kind == "output":
            kwargs["getter"] = (lambda n=v.name: output(slave, n))
        else:
            kwargs["getter"] = (lambda n=v.name: slave._values[n])
            kwargs["setter"] = (lambda value, n=v.name, k=v.kind: _set(slave, n, k, value))
        slave.register_variable(_TYPES[v.type](v.name, **kwargs), nested=False)
    assert all(var.value_reference == vr for vr, var in slave.vars.items())


def outputs(slave) -> list:
    """Every output in registration order (NaN while the parameters are invalid),
    computed once per change of inputs, parameters, time or state."""
    if slave._cache is None:
        c = core(slave)
        slave._cache = [float("nan")] * slave._n_out if c is None else slave._outputs(c)
    return slave._cache


def output(slave, name: str) -> float:
    """One output by name (pythonfmu's per-variable getter; the FMI calls use
    ``get_real``)."""
    names = [v.name for v in slave._spec if v.kind == "output"]
    return outputs(slave)[names.index(name)]


def get_real(slave, vrs) -> list:
    """fmi2GetReal: one evaluation of the outputs for any number of them (every
    output in registration order, what a master reads per step, is one copy)."""
    if vrs == slave._output_vrs:
        return list(outputs(slave))
    table = slave._real_vr
    out = None
    values = []
    for vr in vrs:
        try:
            i, name, _ = table[vr]
        except KeyError:
            fatal(slave, TypeError(f"Variable with valueReference={vr} is not of type Real!"))
        if i is None:
            values.append(float(slave._values[name]))
        else:
            if out is None:
                out = outputs(slave)
            values.append(out[i])
    return values


def set_real(slave, vrs, values) -> None:
    """fmi2SetReal: store the values, then forget the cached outputs."""
    table = slave._real_vr
    for vr, value in zip(vrs, values):
        try:
            i, name, kind = table[vr]
        except KeyError:
            fatal(slave, TypeError(f"Variable with valueReference={vr} is not of type Real!"))
        if i is not None:
            fatal(slave, TypeError(f"Variable with valueReference={vr} is an output: "
                                   "it cannot be set"))
        _set(slave, name, kind, value)


def _set(slave, name, kind, value) -> None:
    if kind == "parameter" and slave._initialised:
        slave.log(f"parameter {name} is fixed: it cannot be set after initialisation",
                  Fmi2Status.error)
        fatal(slave, ValueError(f"parameter {name} is fixed after initialisation"))
    slave._values[name] = value
    slave._cache = slave._now = None
    if kind == "parameter":
        slave._core = None                 # rebuilt from the new parameters


def params(slave, names) -> dict:
    """{name: value} of the given parameters, cast to their FMI type."""
    types = {v.name: v.type for v in slave._spec}
    return {n: _CAST[types[n]](slave._values[n]) for n in names}


def inputs(slave, fraction: float = 1.0) -> dict:
    """{input name: value} interpolated linearly between the inputs of the previous
    communication point (fraction 0) and the current ones (fraction 1)."""
    now = slave._now
    if now is None:                        # a new dict per change: never mutated
        values = slave._values
        now = slave._now = {n: float(values[n]) for n in slave._input_names}
    if slave._previous is None or fraction == 1.0:
        return now
    return {n: slave._previous[n] + fraction * (x - slave._previous[n])
            for n, x in now.items()}


def derived(slave, values: dict, compute):
    """``compute()``, a value derived from the input dict ``values`` (from
    :func:`inputs`), remembered for the last dict: the step and the outputs of a
    communication point then share it. Never mutate what it returns."""
    kept = slave._derived
    if kept is not None and kept[0] is values:
        return kept[1]
    value = compute()
    slave._derived = (values, value)      # holds the dict: its id is not reused
    return value


def time(slave) -> float:
    """The FMU's current time [s] (the last communication point reached)."""
    return slave._time


def core(slave):
    """The physics object, built from the current parameters if needed (also in
    initialisation mode, so outputs can be read there); None if they are invalid."""
    if slave._core is None:
        try:
            slave._core = slave._make_core()
            slave._start_core(slave._core, slave._t0)
        except Exception:                   # reported at exitInitializationMode
            slave._core = None
    return slave._core


def fatal(slave, exc: Exception):
    """Raise ``exc`` out of an FMI callback (pythonfmu 0.7 turns it into
    fmi2Fatal), compensating the binary's double release of the slave's
    references (:func:`pythonfmu_binary.compensate_fatal_release`)."""
    pythonfmu_binary.compensate_fatal_release(slave)
    raise exc


# ------------------------------------------------------------------- FMI callbacks
def setup_experiment(slave, start_time, stop_time=None, tolerance=None) -> None:
    slave._t0 = float(start_time)
    slave._time = slave._t0


def exit_initialization_mode(slave) -> None:
    """Validate the parameters and compute the initial state from the t0 inputs.
    A bad parameter raises (-> fmi2Fatal) after logging a message that names it."""
    try:                                   # a core built in initialisation mode is
        built = slave._core                # from the current parameters: reuse it
        if built is None:
            built = slave._make_core()
    except Exception as exc:
        message = f"{slave.modelName} '{slave.instance_name}': bad parameter: {exc}"
        slave.log(message, Fmi2Status.error)
        fatal(slave, ValueError(message))
    slave._core = built
    slave._time = slave._t0
    slave._start_core(built, slave._t0)
    slave._previous = inputs(slave)
    slave._initialised = True
    slave._cache = None


def do_step(slave, current_time, step_size, no_set_fmu_state_prior=False) -> bool:
    """Advance from ``current_time`` to ``current_time + step_size`` in
    ``substeps`` Newmark steps; inputs set before the call are the values at the
    end of the step. Returns False (fmi2Discard, error logged, nothing changed) on
    a non-positive step, a communication point other than the FMU's time or a
    non-finite input."""
    h = float(step_size)
    t = float(current_time)
    if not slave._initialised:
        slave.log("fmi2DoStep before fmi2ExitInitializationMode", Fmi2Status.error)
        return False
    if not (math.isfinite(h) and h > 0.0):
        slave.log(f"fmi2DoStep: step size {step_size!r} s must be positive",
                  Fmi2Status.error)
        return False
    if not math.isfinite(t) or abs(t - slave._time) > 1e-9 * max(abs(t), h, 1.0):
        slave.log(f"fmi2DoStep: communication point {current_time!r} s does not match "
                  f"the FMU time {slave._time!r} s", Fmi2Status.error)
        return False
    bad = [(n, x) for n, x in inputs(slave).items() if not math.isfinite(x)]
    if bad:
        slave.log(f"fmi2DoStep at t = {t!r} s: input {bad[0][0]} = {bad[0][1]!r} is not "
                  "finite", Fmi2Status.error)
        return False
    m = int(slave._values.get("substeps", 1))
    slave._cache = None
    try:
        for k in range(1, m + 1):
            slave._step_core(slave._core, t + h * k / m, k / m, h / m)
    except Exception as exc:
        slave.log(f"fmi2DoStep at t = {t!r} s: {type(exc).__name__}: {exc}",
                  Fmi2Status.error)
        fatal(slave, exc)
    slave._time = t + h
    slave._previous = inputs(slave)
    slave._cache = None
    return True


# ----------------------------------------------------------------------- FMU state
_STATE_ATTRS = ("_initialised", "_t0", "_time")


def get_fmu_state(slave) -> dict:
    """Everything that evolves: the variable values and previous inputs (dicts
    of numbers, copied), the time, and the core with a copy of its state arrays
    (the core object itself -- constant matrices, mode shapes -- is shared, not
    copied; it only changes when a parameter is set, which makes a new one)."""
    c = slave._core
    return {"version": _STATE_VERSION, "model": slave.modelName,
            "_values": dict(slave._values),
            "_previous": None if slave._previous is None else dict(slave._previous),
            "_core": c, "core_state": c.save() if hasattr(c, "save") else None,
            **{a: getattr(slave, a) for a in _STATE_ATTRS}}


def set_fmu_state(slave, state: dict) -> None:
    if state.get("version") != _STATE_VERSION or state.get("model") != slave.modelName:
        fatal(slave, ValueError(f"FMU state of {state.get('model')!r} (version "
                                f"{state.get('version')!r}) cannot be set on "
                                f"{slave.modelName}"))
    for a in _STATE_ATTRS:
        setattr(slave, a, state[a])
    slave._values = dict(state["_values"])      # copy again: the state may be set twice
    slave._previous = None if state["_previous"] is None else dict(state["_previous"])
    slave._core = state["_core"]
    slave._now = None
    if state["core_state"] is not None:
        slave._core.restore(state["core_state"])  # restore() copies the arrays
    slave._cache = None


def state_to_bytes(state: dict) -> bytes:
    return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)


def state_from_bytes(data: bytes) -> dict:
    return pickle.loads(data)


# ----------------------------------------------------------------- modelDescription
def to_xml(slave, model_options=None) -> Element:
    """pythonfmu's modelDescription plus units, model options and a truthful
    ModelStructure (dependencies from ``fmus.interface``)."""
    root = Fmi2Slave.to_xml(slave, dict(model_options or {}))
    cosim = root.find("CoSimulation")
    for key, value in MODEL_OPTIONS.items():
        cosim.set(key, value)
    _add_units(root, slave._spec)
    _add_structure(root, slave._spec)
    return root


def _add_units(root: Element, spec) -> None:
    used = sorted({v.unit for v in spec if v.type == "Real"})
    definitions = Element("UnitDefinitions")
    for name in used:
        unit = SubElement(definitions, "Unit", name=name)
        SubElement(unit, "BaseUnit", {k: str(e) for k, e in interface.UNITS[name].items()})
    position = list(root).index(root.find("CoSimulation")) + 1
    root.insert(position, definitions)
    units = {v.name: v.unit for v in spec}
    nominals = {v.name: v.nominal for v in spec if v.nominal is not None}
    for sv in root.find("ModelVariables"):
        real = sv.find("Real")
        if real is not None:
            real.set("unit", units[sv.get("name")])
            if sv.get("name") in nominals:
                real.set("nominal", repr(float(nominals[sv.get("name")])))


def _add_structure(root: Element, spec) -> None:
    index = {v.name: i + 1 for i, v in enumerate(spec)}
    structure = root.find("ModelStructure")
    for child in list(structure):
        structure.remove(child)
    outputs = [v for v in spec if v.kind == "output"]
    parameters = [index[v.name] for v in spec if v.kind == "parameter"]
    node = SubElement(structure, "Outputs")
    for v in outputs:
        _unknown(node, index[v.name], sorted(index[d] for d in v.depends))
    node = SubElement(structure, "InitialUnknowns")
    for v in outputs:
        # in initialisation mode an output may also depend on every parameter
        _unknown(node, index[v.name], sorted(parameters + [index[d] for d in v.depends]))


def _unknown(parent: Element, index: int, dependencies) -> None:
    attrib = {"index": str(index), "dependencies": " ".join(map(str, dependencies))}
    if dependencies:
        attrib["dependenciesKind"] = " ".join("dependent" for _ in dependencies)
    SubElement(parent, "Unknown", attrib)


# ------------------------------------------------------------------ FMU classes
HOST_REQUIREMENTS = ("Host: Linux x86-64 with glibc >= 2.32 and the libstdc++ of GCC "
                     ">= 12; the FMU runs Python inside the host process: CPython >= 3.10 "
                     "with numpy and scipy (pythonfmu is packed in the FMU). A native "
                     "(C/C++) host needs that Python's libpython loadable.")
INPUT_TIMING = ("Inputs set before fmi2DoStep(t, h) act as their values at t + h (with "
                "substeps > 1, interpolated linearly from those at t), so a host that "
                "samples a signal at the communication points sees its effect one step "
                "late (with the RoadProfile FMU in a Jacobi loop, two: over a 20 mm bump "
                "at 80 km/h and h = 1 ms, 11.5 % of the peak contact force pointwise, "
                "the peak itself within 0.02 %); a smaller step reduces it in "
                "proportion, substeps do not.")


def first_paragraph(doc: str) -> str:
    """The first paragraph of a docstring on one line (an FMU's description)."""
    return " ".join(doc.split("\n\n")[0].split())


def fmu_class(cls):
    """Class decorator: the shared callbacks and metadata of every VBI FMU.

    The FMU class must still derive directly from ``Fmi2Slave`` (see the module
    docstring), so the callbacks are attached to it rather than inherited.
    """
    from pythonfmu.default_experiment import DefaultExperiment

    cls.author, cls.version, cls.license = "vbi-cosim", "0.1.0", "MIT"
    cls.description = f"{cls.description} {HOST_REQUIREMENTS}"
    cls.default_experiment = DefaultExperiment(start_time=0.0, stop_time=5.0,
                                               step_size=DEFAULT_STEP)
    for name, function in (("to_xml", to_xml), ("setup_experiment", setup_experiment),
                           ("exit_initialization_mode", exit_initialization_mode),
                           ("do_step", do_step), ("get_real", get_real),
                           ("set_real", set_real), ("_get_fmu_state", get_fmu_state),
                           ("_set_fmu_state", set_fmu_state)):
        setattr(cls, name, function)
    cls._fmu_state_to_bytes = staticmethod(state_to_bytes)
    cls._fmu_state_from_bytes = staticmethod(state_from_bytes)
    abc.update_abstractmethods(cls)       # do_step was abstract when cls was made
    return cls


def requirement_missing(model_name: str, error: ImportError) -> type:
    """A stand-in slave class for an FMU whose Python requirements are missing.

    Instantiating it logs one line naming the missing package through the host's
    logger (status error, with logging on or off), then raises, so that
    ``fmi2Instantiate`` fails; nothing else runs. The entry script of a packed FMU
    uses it when importing the FMU's class raises ImportError.
    """
    missing = getattr(error, "name", None) or str(error)
    if missing.split(".")[0] != (__package__ or "").split(".")[0]:
        missing = missing.split(".")[0]    # a third-party package: its install name
    message = (f"{model_name}: the Python that runs this FMU lacks {missing!r} "
               f"({error}). {HOST_REQUIREMENTS}")

    def __init__(self, **kwargs):
        pythonfmu_binary.log_to_host(kwargs.get("logger"),
                                     str(kwargs.get("instance_name", "")), message)
        raise ImportError(message)

    def do_step(self, current_time, step_size, no_set_fmu_state_prior=False):
        return False

    return type(model_name, (Fmi2Slave,), {"__init__": __init__, "do_step": do_step,
                                          "description": message})
