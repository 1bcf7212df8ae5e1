"""Build the three VBI FMUs with pythonfmu: isolated, reproducible, cached.

Each FMU packs its code as one private package whose name is unique to the FMU
and its build, ``vbi_<model>_<digest>`` (the model identifier in lower case and
12 hex digits of the FMU's digest): the runtime modules of ``fmus``, its class
module and a copy of ``vbi_cosim``, imported relatively. pythonfmu's entry script
``<package>_fmu.py`` only imports the class. So nothing of ours enters a host's
``sys.modules`` under a generic name, and FMUs of different builds run side by
side in one process, each its own code. Everything an FMU runs is imported when
its first instance is made, so a host that deletes the extracted folder
afterwards (fmpy's ``simulate_fmu`` does) can still make more instances.

The digest is a SHA-256 over the packed sources, the pythonfmu version, the model
identifier and the start values the FMU is built with; the GUID is derived from
it and the archive is written with fixed timestamps and order, so the same
inputs give the same FMU, byte for byte.

``ensure_fmus()`` returns {model identifier: path}, building only what is
missing: by default into the per-user cache ``$VBI_COSIM_FMU_CACHE`` (else
``$XDG_CACHE_HOME/vbi-cosim/fmus``, else ``~/.cache/vbi-cosim/fmus``), one folder
per digest of the sources and start values; or into a folder given by the
caller, where a stamp file records that digest.

Build specs. An FMU of any class is described by an :class:`FmuSpec`: its model
identifier (= class name), the ``fmus`` module that defines the class, its start
values, a build-time LAYOUT (a JSON-able dict, e.g. the number of contact points
or axles and the names of the output points: the class reads it at ``__init__``
to register its variables) and resource files (e.g. a bridge definition JSON, a
modes CSV), which land in the FMU's ``resources/`` folder; the class opens them
from ``self.resources``, never from the build machine. The packed
``start_values.py`` holds ``START`` and ``LAYOUT``. The digest, the GUID and the
cache folder cover the layout and the resources' bytes (their names and
content, not the path they were read from). :func:`ensure_fmu` builds one spec
(:func:`ensure_specs` several in one build) only when missing or out of date;
the three default FMUs are the specs of :func:`default_specs` (no layout, no
resources), so their digests and files are what they were. A built FMU is
up to date when the GUID in its modelDescription is the one of its digest.
"""
from __future__ import annotations

import ast
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

from . import interface

HERE = Path(__file__).resolve().parent
RUNTIME = ("interface.py", "pythonfmu_binary.py", "slave_base.py", "steppers.py",
           "physics.py", "start_values.py")
"""The modules of ``fmus`` packed into every FMU (besides its class module)."""
STAMP = ".vbi-fmus.json"
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)


def cache_root() -> Path:
    """The per-user folder of FMU builds (see the module docstring)."""
    if os.environ.get("VBI_COSIM_FMU_CACHE"):
        return Path(os.environ["VBI_COSIM_FMU_CACHE"]).expanduser().resolve()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base).expanduser().resolve() / "vbi-cosim" / "fmus"


def core_dir() -> Path:
    """The folder of the physics core ``vbi_cosim.core``: what every FMU packs."""
    import vbi_cosim.core
    return Path(vbi_cosim.core.__file__).resolve().parent


def core_files() -> list[Path]:
    """The files of the physics core that an FMU packs, sorted: its Python modules."""
    root = core_dir()
    return sorted(p for p in root.rglob("*.py") if "__pycache__" not in p.parts)


def source_hash() -> str:
    """SHA-256 over the packed FMU sources, the packed core and the pythonfmu
    version (hex)."""
    import pythonfmu
    h = hashlib.sha256(f"pythonfmu {pythonfmu.__version__}\n".encode())
    files = [HERE / f for f in RUNTIME + tuple(f"{m}.py" for m in interface.MODULES.values())]
    root = core_dir()
    for path in files:
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    for path in core_files():
        rel = "core/" + path.relative_to(root).as_posix()
        h.update(rel.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def fmu_digest(source: str, model: str, start: dict, layout: dict | None = None,
               resources: tuple = (), module: str | None = None) -> str:
    """The digest of one FMU: its sources, model identifier, start values and, when
    given, its layout, resources ((name, bytes) pairs) and class module (an FMU
    without them has the digest it always had)."""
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


def package_name(model: str, digest: str) -> str:
    """The private package name of an FMU (unique to the model and its digest)."""
    return f"vbi_{model.lower()}_{digest[:12]}"


def _packed_physics() -> str:
    """``physics.py`` as packed: every ``from vbi_cosim.core`` made relative."""
    text = (HERE / "physics.py").read_text()
    packed, n = re.subn(r"^from vbi_cosim\.core\b", "from .core", text, flags=re.M)
    assert n, "physics.py imports nothing from vbi_cosim.core"
    return packed


def _start_values_module(model: str, start: dict, layout: dict | None = None) -> str:
    lines = [f'"""The start values and layout the {model} FMU was built with (written '
             'by the vbi-cosim build; see fmus/start_values.py)."""', "", "START = {"]
    lines += [f"    {name!r}: {value!r}," for name, value in sorted(start.items())]
    lines += ["}", "", f"LAYOUT = {_json_layout(layout or {})!r}", ""]
    return "\n".join(lines)


def _entry_script(model: str, package: str, module: str) -> str:
    return f'''"""pythonfmu entry point of the {model} FMU (written by the vbi-cosim build).

Imports the FMU's class from its private package. If a package that the FMU
needs is missing, a stand-in class reports it through the host's logger at
fmi2Instantiate.
"""
from {package} import pythonfmu_binary

pythonfmu_binary.compensate_borrowed_globals(globals(), locals())

try:
    from {package}.{module} import {model}
except ImportError as missing:
    from {package}.slave_base import requirement_missing
    {model} = requirement_missing("{model}", missing)
'''


def _check_relative_imports(folder: Path, module: str) -> None:
    """Refuse a packed module that imports ``vbi_cosim``, ``fmus`` or a runtime
    module by an absolute name (it would escape the private package)."""
    ours = {"vbi_cosim", "fmus", module} | {Path(f).stem for f in RUNTIME} \
        | set(interface.MODULES.values())
    for path in folder.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module or ""]
            bad = [n for n in names if n.split(".")[0] in ours]
            if bad:
                raise RuntimeError(f"{path.name}: absolute import of {bad[0]!r} would "
                                   "escape the FMU's private package")


def _stage(stage: Path, spec: FmuSpec, package: str) -> tuple[Path, Path]:
    """Write the entry script and the private package of one FMU into ``stage``;
    return (script, package folder)."""
    model = spec.model
    folder = stage / package
    folder.mkdir(parents=True)
    for name in RUNTIME + (f"{spec.module}.py",):
        shutil.copy2(HERE / name, folder / name)
    (folder / "physics.py").write_text(_packed_physics())
    (folder / "start_values.py").write_text(
        _start_values_module(model, spec.start, spec.layout))
    (folder / "__init__.py").write_text(
        f'"""The private code of the {model} FMU (vbi-cosim build {package})."""\n')
    root = core_dir()
    for path in core_files():
        dest = folder / "core" / path.relative_to(root)
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(path, dest)
    _check_relative_imports(folder, spec.module)
    script = stage / f"{package}_fmu.py"
    script.write_text(_entry_script(model, package, spec.module))
    return script, folder


_WORKER = r"""
import importlib, json, os, sys
from pythonfmu.builder import FmuBuilder
for script, package, module, dest in json.loads(sys.argv[1]):
    sys.path.insert(0, os.path.dirname(script))
    importlib.import_module(module)  # an import error fails the build, no stand-in
    FmuBuilder.build_FMU(script, dest=dest, project_files=[package])
"""


def guid_of(digest: str) -> str:
    """The GUID of the FMU of ``digest``."""
    return "{" + str(uuid.UUID(hex=digest[:32])) + "}"


def fmu_guid(fmu: str | os.PathLike) -> str | None:
    """The GUID in the modelDescription of ``fmu``; None if it is not a readable FMU."""
    try:
        with zipfile.ZipFile(fmu) as z:
            xml = z.read("modelDescription.xml").decode()
    except (OSError, KeyError, zipfile.BadZipFile, UnicodeDecodeError):
        return None
    found = re.search(r'guid="([^"]*)"', xml)
    return found.group(1) if found else None


def _reproducible(fmu: Path, digest: str, resources: dict | None = None) -> None:
    """Rewrite ``fmu`` with the GUID of ``digest``, ``resources`` ({name: bytes})
    added as ``resources/<name>``, no generation date, and entries in a fixed
    order with fixed timestamps and permissions."""
    guid = guid_of(digest)
    with zipfile.ZipFile(fmu) as z:
        entries = {i.filename: z.read(i) for i in z.infolist() if not i.is_dir()}
    for name, data in (resources or {}).items():
        entry = f"resources/{name}"
        if entry in entries:
            raise RuntimeError(f"resource {name!r} collides with an entry of the FMU")
        entries[entry] = data
    xml = entries["modelDescription.xml"].decode()
    xml = re.sub(r'guid="[^"]*"', f'guid="{guid}"', xml, count=1)
    xml = re.sub(r'\s+generationDateAndTime="[^"]*"', "", xml, count=1)
    entries["modelDescription.xml"] = xml.encode()
    tmp = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            add_entry(z, name, entries[name],
                      0o755 if name.startswith("binaries/") else 0o644)
    os.replace(tmp, fmu)


def add_entry(archive: zipfile.ZipFile, name: str, data: bytes, mode: int = 0o644,
              ) -> None:
    """Add one deflated entry with a fixed timestamp and ``mode``, so that the
    same inputs give the same archive, byte for byte."""
    info = zipfile.ZipInfo(name, date_time=_ZIP_TIME)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = mode << 16
    archive.writestr(info, data)


def build_specs(specs, out_dir: str | os.PathLike) -> dict[str, Path]:
    """Build the FMUs of ``specs`` (``FmuSpec``) into ``out_dir`` (always), in one
    build process; return {spec name: path}.

    Raises ValueError for two specs of the same name, RuntimeError naming
    pythonfmu's last error line if the build fails; the FMUs already in
    ``out_dir`` are then left as they were.
    """
    specs = tuple(specs)
    names = [spec.name for spec in specs]
    if len(set(names)) != len(names):
        raise ValueError(f"build_specs: two specs named alike in {names!r} (give FmuSpec.name)")
    out = Path(out_dir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    source = source_hash()
    with tempfile.TemporaryDirectory(prefix="vbi-fmus-", dir=out) as tmp:
        tmp = Path(tmp)
        jobs, digests = [], {}
        for spec in specs:
            digests[spec.name] = spec.digest(source)
            package = package_name(spec.model, digests[spec.name])
            script, folder = _stage(tmp / "stage" / spec.name, spec, package)
            jobs.append((str(script), str(folder), f"{package}.{spec.module}",
                         str(tmp / spec.file_name)))
        # a clean child: the staged copies, not the installed fmus/vbi_cosim, are built
        env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        done = subprocess.run([sys.executable, "-c", _WORKER, json.dumps(jobs)],
                              cwd=tmp, env=env, capture_output=True, text=True)
        if done.returncode != 0:
            tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["?"]
            raise RuntimeError(f"building the FMUs failed: {tail[0]}")
        paths = {}
        for spec in specs:
            built = tmp / spec.file_name
            _reproducible(built, digests[spec.name], spec.resources)
            paths[spec.name] = out / spec.file_name
            os.replace(built, paths[spec.name])
    return paths


def build_fmus(out_dir: str | os.PathLike, start_values: dict | None = None,
               ) -> dict[str, Path]:
    """Build all three FMUs into ``out_dir`` (always); return {name: path}.

    ``start_values`` = {model identifier: {parameter: value}} replaces the
    interface's start values of those parameters in the FMUs built.
    Raises RuntimeError naming pythonfmu's last error line if the build fails;
    the FMUs already in ``out_dir`` are then left as they were.
    """
    out = Path(out_dir).resolve()
    start_values = start_values or {}
    paths = build_specs(default_specs(start_values), out)
    stamp = {"hash": _stamp_hash(source_hash(), start_values),
             "fmus": {n: p.name for n, p in paths.items()}}
    (out / STAMP).write_text(json.dumps(stamp, indent=1))
    return paths


def _stamp_hash(source: str, start_values: dict) -> str:
    return hashlib.sha256(json.dumps(
        [source, {m: fmu_digest(source, m, dict(start_values.get(m, {})))
                  for m in interface.FMU_NAMES}]).encode()).hexdigest()


def up_to_date(out_dir: str | os.PathLike | None = None,
               start_values: dict | None = None) -> dict[str, Path] | None:
    """{name: path} if the folder holds FMUs built from the current sources with
    these start values; else None. ``out_dir`` None: the cache folder."""
    out = build_folder(out_dir, start_values)
    try:
        stamp = json.loads((out / STAMP).read_text())
    except (OSError, ValueError):
        return None
    paths = {n: out / f for n, f in stamp.get("fmus", {}).items()}
    source = source_hash()
    if stamp.get("hash") != _stamp_hash(source, start_values or {}) \
            or set(paths) != set(interface.FMU_NAMES) \
            or not all(p.is_file() for p in paths.values()):
        return None
    for spec in default_specs(start_values):     # not overwritten by another build
        if fmu_guid(paths[spec.name]) != guid_of(spec.digest(source)):
            return None
    return paths


def build_folder(out_dir: str | os.PathLike | None, start_values: dict | None = None,
                 ) -> Path:
    """``out_dir`` made absolute, or for None the cache folder of these sources
    and start values."""
    if out_dir is not None:
        return Path(out_dir).resolve()
    return cache_root() / _stamp_hash(source_hash(), start_values or {})[:16]


def _locked_build(out: Path, is_current, build, quiet: bool, announce, what: str):
    """``is_current()`` if true, else ``build()`` under a lock file in ``out``
    (created if missing, removed again if the build fails)."""
    paths = is_current()
    if paths is not None:
        return paths
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    try:
        with open(out / ".lock", "w") as lock:
            try:
                import fcntl
                fcntl.flock(lock, fcntl.LOCK_EX)
            except ImportError:             # Windows: no lock
                pass
            paths = is_current()            # built by another process meanwhile?
            if paths is None:
                if not quiet:
                    line = f"building {what} in {out} (sources changed or not built)"
                    (announce or (lambda s: print(s, file=sys.stderr)))(line)
                paths = build()
    except BaseException:
        if created:
            shutil.rmtree(out, ignore_errors=True)
        raise
    return paths


def ensure_fmus(out_dir: str | os.PathLike | None = None, *, quiet: bool = True,
                start_values: dict | None = None, announce=None) -> dict[str, Path]:
    """The FMUs, built only if missing or out of date.

    ``out_dir`` None: the per-user cache (a folder per source digest). A lock
    file serialises concurrent callers. When it builds and ``quiet`` is false,
    one line says where, through ``announce`` (default: print to stderr). A
    failed build leaves no folder that it created.
    """
    out = build_folder(out_dir, start_values)
    return _locked_build(out, lambda: up_to_date(out, start_values),
                         lambda: build_fmus(out, start_values), quiet, announce, "the FMUs")


def spec_folder(spec: FmuSpec, out_dir: str | os.PathLike | None = None,
                source: str | None = None) -> Path:
    """``out_dir`` made absolute, or for None the cache folder of this spec's
    digest (``cache_root() / "specs" / <16 hex digits>``; ``source``: the
    ``source_hash()`` if known)."""
    if out_dir is not None:
        return Path(out_dir).resolve()
    return cache_root() / "specs" / spec.digest(source)[:16]


def _stale(specs, folder: Path, source: str) -> list:
    """The specs whose FMU in ``folder`` is missing or not of their digest."""
    return [s for s in specs if fmu_guid(folder / s.file_name) != guid_of(s.digest(source))]


def ensure_specs(specs, out_dir: str | os.PathLike | None = None, *, quiet: bool = True,
                 announce=None) -> dict[str, Path]:
    """{spec name: path} of the FMUs of ``specs``, building (in one build) only
    those missing or out of date (an FMU whose GUID is not that of its spec's
    digest). ``out_dir`` None: each in the cache folder of its digest
    (:func:`spec_folder`); else all in ``out_dir`` as ``<spec name>.fmu``. Locking,
    ``quiet`` and ``announce`` as :func:`ensure_fmus`."""
    specs = tuple(specs)
    source = source_hash()
    groups: dict[Path, list] = {}
    for spec in specs:
        groups.setdefault(spec_folder(spec, out_dir, source), []).append(spec)
    paths = {}
    for folder, group in groups.items():
        found = {s.name: folder / s.file_name for s in group}

        def current(group=group, folder=folder, found=found):
            return None if _stale(group, folder, source) else found

        def build(group=group, folder=folder, found=found):
            return {**found, **build_specs(_stale(group, folder, source), folder)}

        what = ", ".join(s.file_name for s in group)
        paths.update(_locked_build(folder, current, build, quiet, announce, what))
    return {spec.name: paths[spec.name] for spec in specs}


def ensure_fmu(spec: FmuSpec, out_dir: str | os.PathLike | None = None, *,
               quiet: bool = True, announce=None) -> Path:
    """The path of the FMU of ``spec``, built only if missing or out of date (see
    :func:`ensure_specs`). Example (a bridge FMU with 4 contact points)::

        from vbi_cosim.fmus import build
        path = build.ensure_fmu(build.bridge_spec(girder, contact_points=4))
    """
    return ensure_specs([spec], out_dir, quiet=quiet, announce=announce)[spec.name]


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


# --- native hosts --------------------------------------------------------------

_NATIVE_MARK = "# vbi-cosim link_libpython: promote libpython for a native host"


def _native_snippet(library: str, site_dirs: list[str]) -> str:
    """Python source put at the top of a linked FMU's entry script (see
    :func:`link_libpython`). Uses only builtin and pure-Python modules until
    libpython is in the global scope."""
    return f'''{_NATIVE_MARK}
def _vbi_native_host():
    import os, sys
    try:
        import _ctypes  # an extension module: needs the Py* symbols in the global scope
        return
    except ImportError as error:
        if "undefined symbol" not in str(error):
            raise
    # A native host loaded the FMU's binary with RTLD_LOCAL, which brought libpython
    # in through the binary's DT_NEEDED entry, but extension modules resolve Py*
    # only in the global scope. dlopen of the loaded library with RTLD_GLOBAL
    # promotes it (the same file: no second copy); the import machinery is the
    # dlopen available here. It then fails for want of a PyInit function, as
    # expected.
    import importlib.machinery, importlib.util
    library = {library!r}
    try:     # the libpython the linker loaded (LD_LIBRARY_PATH may have chosen another)
        with open("/proc/self/maps") as maps:
            for line in maps:
                path = line.split(maxsplit=5)[-1].strip()
                if os.path.basename(path) == os.path.basename(library):
                    library = path
                    break
    except OSError:
        pass
    flags = sys.getdlopenflags()
    sys.setdlopenflags(os.RTLD_NOW | os.RTLD_GLOBAL)
    try:
        loader = importlib.machinery.ExtensionFileLoader("_vbi_libpython", library)
        loader.create_module(importlib.util.spec_from_file_location(
            "_vbi_libpython", library, loader=loader))
    except ImportError:
        pass
    finally:
        sys.setdlopenflags(flags)
    # the interpreter of a native host finds its prefix from the compiled-in value,
    # not from a virtual environment: add the building Python's site folders
    # (numpy, scipy) behind its own
    import site
    for folder in {site_dirs!r}:
        if folder not in sys.path and os.path.isdir(folder):
            site.addsitedir(folder)


_vbi_native_host()
del _vbi_native_host
'''


def patchelf_command() -> str:
    """The patchelf executable (of this Python's scripts folder or PATH); RuntimeError
    saying what to install if there is none."""
    import sysconfig
    found = shutil.which("patchelf", path=os.pathsep.join(
        [sysconfig.get_path("scripts"), os.environ.get("PATH", "")]))
    if found is None:
        raise RuntimeError("link_libpython needs patchelf: pip install patchelf")
    return found


def link_libpython(fmu: str | os.PathLike) -> Path:
    """Make ``fmu`` (built by :func:`build_fmus`) loadable in a native FMI host on
    Linux, such as the ``ecos`` command line or a container FMU in a C/C++ master;
    the FMU is rewritten in place and returned. Opt-in: the default build does
    not do this (see "Not safe" below).

    pythonfmu 0.7's binary has undefined ``Py*`` symbols and no libpython
    dependency: it relies on the host's interpreter, so a host without Python
    fails to load it (ecos then crashes on the null instance). This step, with
    ``patchelf`` (PyPI package ``patchelf``):

    1. adds to ``binaries/linux64/<model>.so`` a DT_NEEDED entry for the
       building Python's libpython *soname* (``INSTSONAME``, e.g.
       ``libpython3.11.so.1.0``) and a DT_RUNPATH to its ``LIBDIR``;
    2. puts a snippet at the top of the entry script that, only when extension
       modules cannot resolve ``Py*`` (the native-host case: the host opened the
       binary with RTLD_LOCAL), promotes that already loaded libpython to the
       global scope and adds the building Python's site-packages folders to
       ``sys.path`` (the embedded interpreter takes its prefix from the
       compiled-in value, so a virtual environment's packages are not found
       otherwise). No environment variable (PYTHONHOME, LD_PRELOAD,
       LD_LIBRARY_PATH) is needed;
    3. gives the FMU a new GUID (a hash of the old one and of the library).

    Safe for:

    * native hosts on a machine where the building Python installation is at
      the same place (the RUNPATH) with numpy and scipy;
    * Python hosts that are a *shared* build (``Py_ENABLE_SHARED``) of the *same*
      X.Y, from any installation: the host has loaded a library with that
      soname, and the dynamic linker satisfies DT_NEEDED with the object already
      loaded under that soname (no second library, the RUNPATH is not searched);
      the snippet finds ``_ctypes`` importable and does nothing.

    Not safe, do not give a linked FMU to:

    * Python hosts that are a *static* build (libpython linked into the
      executable, e.g. Debian/Ubuntu's ``/usr/bin/python3.x``): no loaded object
      has the soname, so the linker maps a second libpython from the RUNPATH
      (dormant, its symbols unused because the executable's come first, but a
      second copy of the interpreter in the process), and where that path does
      not exist the FMU does not load at all, although the unlinked FMU would;
    * Python hosts of another X.Y (a second, different libpython is mapped);
    * other machines: the RUNPATH is an absolute path of this one.

    An FMU linked already is returned unchanged. Raises RuntimeError (no change
    to the FMU) if this Python is not a shared build, the platform is not Linux,
    or patchelf is missing.
    """
    import sysconfig
    fmu = Path(fmu)
    if not sys.platform.startswith("linux"):
        raise RuntimeError("link_libpython: Linux only")
    soname, libdir = sysconfig.get_config_var("INSTSONAME"), sysconfig.get_config_var("LIBDIR")
    if not sysconfig.get_config_var("Py_ENABLE_SHARED") or not soname or \
            not (Path(libdir) / soname).is_file():
        raise RuntimeError(f"link_libpython needs a shared-library build of CPython "
                           f"(--enable-shared); {sys.executable} is a static build")
    library = str(Path(libdir) / soname)
    patchelf = patchelf_command()
    site_dirs = list(dict.fromkeys(sysconfig.get_path(k) for k in ("purelib", "platlib")))
    with zipfile.ZipFile(fmu) as z:
        entries = {i.filename: z.read(i) for i in z.infolist() if not i.is_dir()}
    xml = entries["modelDescription.xml"].decode()
    model = re.search(r'modelIdentifier="([^"]+)"', xml).group(1)
    old_guid = re.search(r'guid="([^"]*)"', xml).group(1)
    binary = f"binaries/linux64/{model}.so"
    script = f"resources/{entries['resources/slavemodule.txt'].decode().strip()}.py"
    if _NATIVE_MARK in entries[script].decode():
        return fmu                                   # linked already
    with tempfile.TemporaryDirectory(prefix="vbi-link-") as tmp:
        so = Path(tmp) / f"{model}.so"
        so.write_bytes(entries[binary])
        needed = subprocess.run([patchelf, "--print-needed", str(so)], check=True,
                                capture_output=True, text=True).stdout.split()
        if soname not in needed:
            subprocess.run([patchelf, "--add-needed", soname, str(so)], check=True,
                           capture_output=True)
        subprocess.run([patchelf, "--set-rpath", libdir, str(so)], check=True,
                       capture_output=True)
        entries[binary] = so.read_bytes()
    text = entries[script].decode()
    head = ast.get_docstring(ast.parse(text), clean=False)
    cut = text.index('"""', text.index('"""') + 3) + 3 if head is not None else 0
    text = text[:cut] + "\n" + _native_snippet(library, site_dirs) + text[cut:]
    entries[script] = text.encode()
    digest = hashlib.sha256(f"{old_guid}\0{library}\0link_libpython".encode()).hexdigest()
    tmp_fmu = fmu.with_suffix(".linking")
    with zipfile.ZipFile(tmp_fmu, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            z.writestr(name, entries[name])
    os.replace(tmp_fmu, fmu)
    _reproducible(fmu, digest)
    return fmu
