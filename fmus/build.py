"""Build FMUs with pythonfmu: isolated, reproducible, cached.

What an FMU packs is ``packing``; what it is built from, ``specs.FmuSpec``. This
module builds specs into FMUs and keeps them in a cache. The digest of an FMU
(``FmuSpec.digest``) gives its GUID, and the archive is written with fixed
timestamps and order, so the same inputs give the same FMU, byte for byte.

``ensure_fmus()`` returns {model identifier: path} of the default FMUs, building
only what is missing: by default into the per-user cache ``$VBI_COSIM_FMU_CACHE``
(else ``$XDG_CACHE_HOME/vbi-cosim/fmus``, else ``~/.cache/vbi-cosim/fmus``), one
folder per digest of the sources and start values; or into a folder given by the
caller, where a stamp file records that digest. :func:`ensure_fmu` builds one
spec (:func:`ensure_specs` several in one build) only when missing or out of
date: a built FMU is up to date when the GUID in its modelDescription is the one
of its digest.
"""
from __future__ import annotations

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
from pathlib import Path

from . import interface
from .packing import package_name, source_hash, stage
from .specs import FmuSpec, default_specs, fmu_digest

STAMP = ".vbi-fmus.json"
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)


def cache_root() -> Path:
    """The per-user folder of FMU builds (see the module docstring)."""
    if os.environ.get("VBI_COSIM_FMU_CACHE"):
        return Path(os.environ["VBI_COSIM_FMU_CACHE"]).expanduser().resolve()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base).expanduser().resolve() / "vbi-cosim" / "fmus"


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


def reproducible(fmu: Path, digest: str, resources: dict | None = None) -> None:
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
            script, folder = stage(tmp / "stage" / spec.name, spec, package)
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
            reproducible(built, digests[spec.name], spec.resources)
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

        from vbi_cosim.fmus import build, specs
        path = build.ensure_fmu(specs.bridge_spec(girder, contact_points=4))
    """
    return ensure_specs([spec], out_dir, quiet=quiet, announce=announce)[spec.name]
