"""Build native FMUs: the generic C kernel of ``sources/`` compiled once per FMI
version and platform and cached (:func:`kernel_library`), and the FMU archive of a
``models.NativeModel`` (:func:`write_fmu`): its modelDescription
(``description``), its model data (``models.model_data``), its sources and the
binary built here.

What a host may set and what is fixed: the run's settings (speed, direction,
initial position, beta, gamma, substeps, unilateral contact) and a beam bridge's
damping ratio take effect; every other parameter (masses, stiffnesses, the
bridge, the road) is baked into the data, and the FMU refuses, at
exitInitializationMode and naming it, a value other than the one it was built
with (rebuild for it).

The GUID is derived from a SHA-256 over the kernel sources, the FMI version and
every file the FMU carries besides its binary, so equal inputs give equal FMUs.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from .description import SOURCE_FILES, SOURCES, build_description, model_description
from .models import DATA_FILE, NativeModel, model_data

PLATFORM = {"2": "linux64", "3": "x86_64-linux"}
"""Binary folder of each FMI version for the Linux x86-64 build made here."""
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)


class CompilerMissing(RuntimeError):
    """No C compiler to build the kernel with."""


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
