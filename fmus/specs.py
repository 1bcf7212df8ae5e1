"""What an FMU is built from: :class:`FmuSpec`, and the specs of our FMUs.

An FMU of any class is described by an :class:`FmuSpec`: its model identifier
(= class name), the ``fmus`` module that defines the class, its start values, a
build-time LAYOUT (a JSON-able dict, e.g. the number of contact points or axles
and the names of the output points: the class reads it at ``__init__`` to
register its variables) and resource files (e.g. a bridge definition JSON, a
modes CSV), which land in the FMU's ``resources/`` folder; the class opens them
from ``self.resources``, never from the build machine. The packed
``start_values.py`` holds ``START`` and ``LAYOUT``. The digest (:func:`fmu_digest`)
covers the packed sources (``packing.source_hash``), the model identifier, the
start values, the layout and the resources' bytes (their names and content, not
the path they were read from). The default FMUs are the specs of
:func:`default_specs` (no layout, no resources); a ModalBridge for any bridge is
:func:`bridge_spec`.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from . import interface
from .packing import HERE, source_hash


def fmu_digest(source: str, model: str, start: dict, layout: dict | None = None,
               resources: tuple = (), module: str | None = None) -> str:
    """The digest of one FMU (hex SHA-256): its sources, model identifier, start
    values and, when given, its layout, resources ((name, bytes) pairs) and class
    module (each left out of the hashed content when empty or the model's own)."""
    content = {"source": source, "model": model,
               "start": {k: repr(v) for k, v in sorted(start.items())}}
    if layout:
        content["layout"] = json.dumps(layout, sort_keys=True)
    if resources:
        content["resources"] = [[name, hashlib.sha256(data).hexdigest()]
                                for name, data in resources]
    if module is not None and module != interface.MODULES.get(model):
        content["module"] = [module, hashlib.sha256(
            (HERE / f"{module}.py").read_bytes()).hexdigest()]
    return hashlib.sha256(json.dumps(content).encode()).hexdigest()


_RESOURCE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")
_MODULE_NAME = re.compile(r"[a-z_][a-z0-9_]*")


def _json_layout(layout) -> dict:
    """``layout`` as plain JSON data (tuples become lists, keys sorted); ValueError
    naming the problem if it is not JSON-able."""
    if not isinstance(layout, dict):
        raise ValueError(f"FmuSpec.layout = {layout!r}: expected a dict")
    try:
        return json.loads(json.dumps(layout, sort_keys=True, allow_nan=False))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"FmuSpec.layout: not JSON data ({exc})") from None


def _resource_bytes(name, content) -> tuple[str, bytes]:
    if not isinstance(name, str) or not _RESOURCE_NAME.fullmatch(name) \
            or name.startswith("vbi_") or name == "slavemodule.txt":
        raise ValueError(f"FmuSpec.resources: name {name!r} must be a plain file name "
                         "(letters, digits, _ . -), not starting with vbi_ and not "
                         "slavemodule.txt (the FMU's own entries)")
    if isinstance(content, (bytes, bytearray)):
        return name, bytes(content)
    if isinstance(content, str):
        if "\n" in content or not Path(content).is_file():
            raise ValueError(f"FmuSpec.resources[{name!r}]: give bytes or the path of an "
                             f"existing file (got {content[:60]!r})")
        return name, Path(content).read_bytes()
    if isinstance(content, os.PathLike):
        path = Path(content)
        if not path.is_file():
            raise ValueError(f"FmuSpec.resources[{name!r}]: no file {str(path)!r}")
        return name, path.read_bytes()
    raise ValueError(f"FmuSpec.resources[{name!r}]: expected bytes or a file path, got "
                     f"{type(content).__name__}")


def _start_value(name, value):
    """A start value as a Python literal (numpy scalars become Python numbers), so
    that the packed ``start_values.py`` can hold it; ValueError otherwise."""
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()
    if not isinstance(value, (bool, int, float, str)):
        raise ValueError(f"FmuSpec.start[{name!r}] = {value!r}: expected a number, a "
                         "Boolean or a string")
    return value


@dataclass(frozen=True, eq=False)
class FmuSpec:
    """What one FMU is built from (see the module docstring).

    ``FmuSpec(model, module=None, start=None, layout=None, resources=None,
    name=None)``:

    - ``model``: the model identifier, the name of the FMU class.
    - ``module``: the module of ``fmus`` defining the class (default
      ``interface.MODULES[model]``).
    - ``start``: {parameter: start value} written into the packed
      ``start_values.START`` (SI units).
    - ``layout``: a JSON-able dict written into the packed
      ``start_values.LAYOUT``; the class reads it at ``__init__``.
    - ``resources``: {file name: bytes or path of a file}; the files are read
      when the spec is made (a later change or deletion of the file does not
      matter) and packed as ``resources/<file name>``.
    - ``name``: the FMU's file stem (default ``model``), so that two builds of
      one class with different layouts can share a folder.

    Raises ValueError naming the bad value (an unknown module, a layout that is
    not JSON data, a resource that is not a plain file name or not readable).
    """

    model: str
    module: str | None = None
    start: dict = field(default_factory=dict)
    layout: dict = field(default_factory=dict)
    resources: dict = field(default_factory=dict)
    name: str | None = None

    def __post_init__(self):
        if not isinstance(self.model, str) or not self.model.isidentifier():
            raise ValueError(f"FmuSpec.model = {self.model!r}: expected the FMU class "
                             "name (a Python identifier)")
        module = self.module if self.module is not None else interface.MODULES.get(self.model)
        if module is None or not _MODULE_NAME.fullmatch(module) \
                or not (HERE / f"{module}.py").is_file():
            raise ValueError(f"FmuSpec.module = {self.module!r}: expected a module of "
                             f"fmus defining {self.model} (none known for that model)")
        name = self.name if self.name is not None else self.model
        if not isinstance(name, str) or not _RESOURCE_NAME.fullmatch(name):
            raise ValueError(f"FmuSpec.name = {name!r}: expected a plain file stem")
        resources = self.resources or {}
        if not isinstance(resources, dict):
            raise ValueError(f"FmuSpec.resources = {resources!r}: expected a dict "
                             "{file name: bytes or path}")
        object.__setattr__(self, "module", module)
        object.__setattr__(self, "name", name)
        object.__setattr__(self, "start", {k: _start_value(k, v)
                                           for k, v in (self.start or {}).items()})
        object.__setattr__(self, "layout", _json_layout(self.layout or {}))
        object.__setattr__(self, "resources", dict(sorted(
            _resource_bytes(k, v) for k, v in resources.items())))

    def digest(self, source: str | None = None) -> str:
        """The FMU's digest (``fmu_digest``) for the current sources (or ``source``)."""
        return fmu_digest(source or source_hash(), self.model, self.start, self.layout,
                          tuple(self.resources.items()), self.module)

    @property
    def file_name(self) -> str:
        return f"{self.name}.fmu"

    def write_resources(self, folder: str | os.PathLike) -> Path:
        """Write the spec's resource files into ``folder`` (created if needed) and
        return it: the ``resources`` folder an in-process instance of the class
        reads, e.g. ``ModalBridge(instance_name=..., resources=folder,
        layout=spec.layout, start=spec.start)``."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in self.resources.items():
            (folder / name).write_bytes(data)
        return folder


def default_specs(start_values: dict | None = None) -> tuple[FmuSpec, ...]:
    """The specs of the three default FMUs (``interface.FMU_NAMES``), with
    ``start_values`` = {model identifier: {parameter: value}} as their start
    values: no layout, no resources."""
    start_values = start_values or {}
    return tuple(FmuSpec(model, start=dict(start_values.get(model, {})))
                 for model in interface.FMU_NAMES)


NOMINAL_AXLE_LOAD = 1e5
"""The force [N] (an axle load of a truck) whose effects a bridge FMU declares as
the FMI ``nominal`` magnitude of its moments (that force at the middle of the
longest span taken as simply supported: P L / 4) and reactions (P): a scale for
hosts, not a result."""


def bridge_layout(bridge, contact_points: int) -> dict:
    """The build-time layout of a ModalBridge for ``bridge`` (a ``params.Bridge`` or
    ``params.Girder``, beam or imported modes) with ``contact_points`` contact
    points (keys: see ``interface.bridge_variables``). Builds the modal basis and
    the load effects once, so a bad bridge or modes file raises ValueError here."""
    from vbi_cosim.core import load_effects, modal
    if not isinstance(contact_points, int) or isinstance(contact_points, bool) \
            or contact_points < 1:
        raise ValueError(f"contact_points = {contact_points!r}: expected an integer >= 1")
    effects = load_effects.load_effects(bridge, modal.modal_basis(bridge))
    return {"contact_points": contact_points,
            "imported_modes": bridge.modes_file is not None,
            "corrected": effects.adjoint is not None,
            "reference_midspan": float(bridge.reference_midspan),
            "nominal": {"moment": NOMINAL_AXLE_LOAD * max(bridge.span_lengths) / 4.0,
                        "reaction": NOMINAL_AXLE_LOAD},
            "points": [{"name": q.name, "x": float(q.x), "effects": list(q.effects)}
                       for q in effects.points],
            "summary": _bridge_summary(bridge)}


def _bridge_summary(bridge) -> str:
    n = len(bridge.span_lengths)
    spans = " + ".join(f"{s:g}" for s in bridge.span_lengths)
    text = (f"a girder of {n} span{'s' if n > 1 else ''} {spans} m, ends "
            f"{'/'.join(bridge.end_supports)}")
    if bridge.segments:
        text += f", {len(bridge.segments)} segment(s) with their own section"
    if bridge.modes_file is not None:
        text += ", modes imported from a modes file"
    return text


def bridge_spec(bridge, contact_points: int, *, start: dict | None = None,
                name: str | None = None) -> FmuSpec:
    """The spec of a ModalBridge FMU for any bridge, with ``contact_points`` contact
    points (interface names ``p{k}_position``, ``p{k}_contact_force``,
    ``p{k}_deflection``; k = 1..N over all vehicles' axles, vehicle 1's first) and
    the load effects of ``load_effects.output_points`` (``{point}_{effect}``).

    The bridge definition is carried as ``resources/bridge.json`` and a modes file
    as ``resources/modes.csv`` (its bytes now: the FMU does not need the original
    file). Start values: the bridge's scalar parameters that remain settable
    (beam: damping_ratio, elements, modes, condense_rotations; imported modes:
    modes), then ``start`` (e.g. beta, gamma, substeps). ``name``: the FMU's file
    stem (default ``ModalBridge``). ValueError for a bad bridge or count.
    """
    from . import bridge_fmu
    if getattr(bridge, "girders", None) is not None:
        raise ValueError("Bridge.girders: the bridge FMUs model line bridges; a deck "
                         "runs monolithic only (vbi-cosim simulate, study)")
    layout = bridge_layout(bridge, contact_points)
    definition = bridge_fmu.bridge_definition(bridge)
    resources = {interface.BRIDGE_RESOURCE:
                 json.dumps(definition, sort_keys=True, indent=1).encode()}
    if bridge.modes_file is not None:
        resources[interface.MODES_RESOURCE] = Path(bridge.modes_file).read_bytes()
    names = {v.name for v in interface.bridge_variables(layout) if v.kind == "parameter"}
    values = {n: getattr(bridge, n) for n in sorted(names) if hasattr(bridge, n)}
    values.update(start or {})
    unknown = sorted(set(values) - names)
    if unknown:
        raise ValueError(f"bridge_spec: start value of {unknown[0]!r}, which this "
                         f"ModalBridge does not have (parameters: {', '.join(sorted(names))})")
    return FmuSpec(interface.BRIDGE, start=values, layout=layout, resources=resources,
                   name=name)
