"""What an FMU packs, and the hash of it.

Each FMU packs its code as one private package whose name is unique to the FMU
and its build, ``vbi_<model>_<digest>`` (the model identifier in lower case and
12 hex digits of the FMU's digest): the runtime modules of ``fmus``, its class
module and a copy of the physics core ``vbi_cosim.core``, imported relatively.
pythonfmu's entry script ``<package>_fmu.py`` only imports the class. So nothing
of ours enters a host's ``sys.modules`` under a generic name, and FMUs of
different builds run side by side in one process, each its own code. Everything
an FMU runs is imported when its first instance is made, so a host that deletes
the extracted folder afterwards (fmpy's ``simulate_fmu`` does) can still make
more instances.

:func:`source_hash` covers exactly what :func:`stage` packs (besides the
per-FMU ``start_values.py``, whose content the spec's digest covers).
"""
from __future__ import annotations

import ast
import hashlib
import re
import shutil
from pathlib import Path

from . import interface

HERE = Path(__file__).resolve().parent
RUNTIME = ("interface.py", "layouts.py", "pythonfmu_binary.py", "slave_base.py", "steppers.py",
           "physics.py", "start_values.py")
"""The modules of ``fmus`` packed into every FMU (besides its class module)."""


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


def package_name(model: str, digest: str) -> str:
    """The private package name of an FMU (unique to the model and its digest)."""
    return f"vbi_{model.lower()}_{digest[:12]}"


def packed_physics() -> str:
    """``physics.py`` as packed: every ``from vbi_cosim.core`` made relative."""
    text = (HERE / "physics.py").read_text()
    packed, n = re.subn(r"^from vbi_cosim\.core\b", "from .core", text, flags=re.M)
    assert n, "physics.py imports nothing from vbi_cosim.core"
    return packed


def start_values_module(model: str, start: dict, layout: dict | None = None) -> str:
    lines = [f'"""The start values and layout the {model} FMU was built with (written '
             'by the vbi-cosim build; see fmus/start_values.py)."""', "", "START = {"]
    lines += [f"    {name!r}: {value!r}," for name, value in sorted(start.items())]
    lines += ["}", "", f"LAYOUT = {layout or {}!r}", ""]
    return "\n".join(lines)


def entry_script(model: str, package: str, module: str) -> str:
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


def check_relative_imports(folder: Path, module: str) -> None:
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


def stage(into: Path, spec, package: str) -> tuple[Path, Path]:
    """Write the entry script and the private package ``package`` of the FMU of
    ``spec`` (a ``specs.FmuSpec``) into the folder ``into``; return (script,
    package folder)."""
    model = spec.model
    folder = into / package
    folder.mkdir(parents=True)
    for name in RUNTIME + (f"{spec.module}.py",):
        shutil.copy2(HERE / name, folder / name)
    (folder / "physics.py").write_text(packed_physics())
    (folder / "start_values.py").write_text(
        start_values_module(model, spec.start, spec.layout))
    (folder / "__init__.py").write_text(
        f'"""The private code of the {model} FMU (vbi-cosim build {package})."""\n')
    root = core_dir()
    for path in core_files():
        dest = folder / "core" / path.relative_to(root)
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(path, dest)
    check_relative_imports(folder, spec.module)
    script = into / f"{package}_fmu.py"
    script.write_text(entry_script(model, package, spec.module))
    return script, folder
