"""Make a built pythonfmu FMU loadable in a native (non-Python) FMI host on Linux:
:func:`link_libpython`. The program it puts into the FMU's entry script is
``native_host_entry.py`` beside this module."""
from __future__ import annotations

import ast
import hashlib
import os
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from .build import reproducible

ENTRY_PROGRAM = Path(__file__).resolve().parent / "native_host_entry.py"
"""The program put at the top of a linked FMU's entry script; its first line marks
a linked FMU."""


def entry_snippet(library: str, site_dirs: list[str]) -> str:
    """Python source put at the top of a linked FMU's entry script: the program of
    :data:`ENTRY_PROGRAM` and its call with ``library`` (the building Python's
    libpython) and ``site_dirs``."""
    return (ENTRY_PROGRAM.read_text() + "\n\n"
            f"_vbi_native_host({library!r}, {site_dirs!r})\n"
            "del _vbi_native_host\n")


def native_mark() -> str:
    """The first line of :data:`ENTRY_PROGRAM`: an entry script holding it is linked."""
    return ENTRY_PROGRAM.read_text().splitlines()[0]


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
    """Make ``fmu`` (built by ``build.build_fmus`` or ``build.build_specs``) loadable in a native FMI host on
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
    if native_mark() in entries[script].decode():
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
    text = text[:cut] + "\n" + entry_snippet(library, site_dirs) + text[cut:]
    entries[script] = text.encode()
    digest = hashlib.sha256(f"{old_guid}\0{library}\0link_libpython".encode()).hexdigest()
    tmp_fmu = fmu.with_suffix(".linking")
    with zipfile.ZipFile(tmp_fmu, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            z.writestr(name, entries[name])
    os.replace(tmp_fmu, fmu)
    reproducible(fmu, digest)
    return fmu
