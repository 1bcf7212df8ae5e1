"""Third-party FMI hosts driving the exported VBI system: one runner per host.

Each runner takes the exported SSP (or the FMUs and the scenario's values, for a
host configured by its own file format), runs it with communication step ``h``
for ``n`` steps and returns a :class:`HostRun`: the host's version, the midspan
deflection and both contact forces as the host saw them, and the road elevation
under the front wheel when the host exposes it (what the host applied: zero
means the FMUs ran their default smooth road, not the scenario's).

Every runner keeps what the host extracts (FMUs, SSPs) in a private folder that
the caller removes (``TMPDIR`` and ``tempfile.tempdir`` point there while the
host runs), and does itself whatever the host needs that a user should not have
to do by hand for a pip-installed host: ecos's ``libtbb.so.12`` from the ``tbb``
wheel (preloaded into this process, or on ``LD_LIBRARY_PATH`` of the ``ecos``
child) and the executable bit of the ``ecos`` binary, which the ecospy wheel
ships without it.
"""
from __future__ import annotations

import contextlib
import csv
import ctypes
import importlib.metadata
import importlib.util
import os
import shutil
import stat
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

SIGNALS = {"midspan": ("bridge", "midspan_deflection"),
           "front": ("vehicle", "axle1_contact_force"),
           "rear": ("vehicle", "axle2_contact_force"),
           "front_elevation": ("road", "p1_elevation")}
"""label -> (component, variable) of the signals a row compares or records (the
half-car's system of ``fmus.system_plan.plan``: axle 1 is the front wheel)."""

SYSTEM_SIGNALS = {"midspan": ("", "midspan_deflection"),
                  "front": ("", "front_contact_force"),
                  "rear": ("", "rear_contact_force")}
"""The same signals as the system output connectors of ``export-ssp
--system-outputs`` (named by the result's wheel names)."""


@dataclass
class HostRun:
    host: str
    version: str
    signals: dict[str, np.ndarray] = field(default_factory=dict)

    def peak(self, label: str) -> float:
        return float(np.abs(self.signals[label]).max())


def version(dist: str) -> str | None:
    """The installed version of distribution ``dist``, or None."""
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return None


@contextlib.contextmanager
def private_temp(folder: Path):
    """Point ``TMPDIR`` and ``tempfile.tempdir`` at ``folder`` while a host runs
    (fmpy.ssp leaves its extracted FMUs behind; ecos and libcosim extract under
    the temp folder too)."""
    folder.mkdir(parents=True, exist_ok=True)
    old_env, old_dir = os.environ.get("TMPDIR"), tempfile.tempdir
    os.environ["TMPDIR"], tempfile.tempdir = str(folder), str(folder)
    try:
        yield folder
    finally:
        tempfile.tempdir = old_dir
        if old_env is None:
            os.environ.pop("TMPDIR", None)
        else:
            os.environ["TMPDIR"] = old_env


# --- fmpy.ssp -----------------------------------------------------------------

def run_fmpy_ssp(ssp: Path, h: float, n: int, work: Path, signals=None) -> HostRun:
    """``fmpy.ssp.simulate_ssp``: a Jacobi loop (every FMU steps from t, then all
    connections are applied), connectors start at 0. It does not read the SSD's
    ParameterBindings. ``signals``: {label: (component, variable)} (default
    ``SIGNALS``)."""
    from fmpy.ssp.simulation import simulate_ssp
    with private_temp(work):
        # stop half a step early: its loop is `while time < stop_time` in floats
        result = simulate_ssp(str(ssp), stop_time=(n - 0.5) * h, step_size=h)
    names = result.dtype.names
    out = {}
    for label, (comp, var) in (signals or SIGNALS).items():
        match = [c for c in names if c.endswith(f"{comp}.{var}")]
        if match:
            out[label] = np.asarray(result[match[0]], dtype=float)
    assert len(result) == n, (len(result), n)
    return HostRun("fmpy.ssp", version("fmpy"), out)


# --- our master: vbi-cosim run-ssp ----------------------------------------------

def run_our_master(ssp: Path, h: float, n: int, work: Path, signals=None) -> HostRun:
    """``vbi-cosim run-ssp`` (the console script beside this Python, Jacobi by
    default) on ``ssp``; the signals read from its ``timeseries.csv`` (row 0 is
    t = 0). ``signals`` as :func:`run_fmpy_ssp`."""
    exe = shutil.which("vbi-cosim", path=str(Path(sys.executable).parent)) or \
        shutil.which("vbi-cosim")
    with private_temp(work / "tmp"):
        done = subprocess.run([exe, "run-ssp", str(ssp), "--step", repr(h), "--stop-time",
                               repr(n * h), "--out", str(work / "out")],
                              capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise RuntimeError(f"vbi-cosim run-ssp failed: {done.stderr.strip()[-2000:]}")
    with open(work / "out" / "timeseries.csv", newline="") as handle:
        rows = list(csv.reader(handle))
    column = {name.split(" [")[0]: i for i, name in enumerate(rows[0])}
    out = {label: np.array([float(r[column[f"{comp}.{var}"]]) for r in rows[2:]])
           for label, (comp, var) in (signals or SIGNALS).items()
           if f"{comp}.{var}" in column}
    return HostRun("vbi-cosim run-ssp", version("vbi-cosim"), out)


# --- libcosim -----------------------------------------------------------------

def run_libcosim(ssp: Path, h: float, n: int, work: Path, signals=None) -> HostRun:
    """libcosim (libcosimpy): applies the SSD's ParameterBindings. ``signals`` as
    :func:`run_fmpy_ssp`."""
    from libcosim_run import run_ssp
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    log_output_level(CosimLogLevel.WARNING)
    with private_temp(work):
        res = run_ssp(ssp, h, n * h, signals=dict(signals or SIGNALS))
    return HostRun("libcosimpy", version("libcosimpy"),
                   {k: v for k, v in res.items() if k != "t"})


# --- ecos ---------------------------------------------------------------------

def ecos_binaries() -> Path | None:
    """The ``binaries`` folder of the ecospy wheel (found without importing it:
    importing ecospy loads libecosc, which needs libtbb first)."""
    spec = importlib.util.find_spec("ecospy")
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(list(spec.submodule_search_locations)[0]) / "binaries"


def tbb_libdir() -> Path | None:
    """The folder of ``libtbb.so.12`` from the ``tbb`` wheel (``<prefix>/lib``)."""
    for lib in (Path(sys.prefix) / "lib", Path(sys.base_prefix) / "lib"):
        if (lib / "libtbb.so.12").is_file():
            return lib
    return None


def ecos_missing() -> str | None:
    """Why the ecos rows cannot run here, or None."""
    if ecos_binaries() is None:
        return "ecospy not installed (pip install ecospy tbb)"
    if tbb_libdir() is None:
        return "libtbb.so.12 not found (pip install tbb)"
    return None


def _load_ecospy():
    ctypes.CDLL(str(tbb_libdir() / "libtbb.so.12"), mode=ctypes.RTLD_GLOBAL)
    import ecospy
    return ecospy


def run_ecospy(ssp: Path, h: float, n: int, work: Path) -> HostRun:
    """The ecospy library API in this process (pythonfmu FMUs run in this
    Python). ecos applies the SSD parameter sets of one name, and only when
    given that name (``init(parameter_set=...)``, ``--parameterSet``); ours are
    named per component ("road" applies only the road's), so by default it runs
    the FMUs' start values."""
    ecospy = _load_ecospy()
    ids = {label: f"{comp}::{var}" for label, (comp, var) in SIGNALS.items()}
    out = {label: np.empty(n) for label in ids}
    with private_temp(work):
        with ecospy.EcosSimulation(ssp_path=str(ssp), step_size=h) as sim:
            if not sim.init():
                raise RuntimeError(f"ecos init failed: {ecospy.EcosLib.get_last_error()}")
            for k in range(n):
                sim.step(1)
                for label, ident in ids.items():
                    out[label][k] = sim.get_real(ident)
    return HostRun("ecospy", version("ecospy"), out)


def ecos_executable(work: Path) -> Path:
    """The wheel's ``ecos`` binary, made executable (the wheel drops the bit);
    a copy in ``work`` if the installed one cannot be changed."""
    exe = ecos_binaries() / "ecos"
    mode = exe.stat().st_mode
    if mode & stat.S_IXUSR:
        return exe
    try:
        exe.chmod(mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
        return exe
    except PermissionError:
        copy = work / "ecos"
        shutil.copy2(exe, copy)
        copy.chmod(0o755)
        return copy


def run_ecos_cli(ssp: Path, h: float, n: int, work: Path) -> HostRun:
    """The ``ecos simulate`` command line: a native host (no Python of its own).
    The only variable set for it is ``LD_LIBRARY_PATH`` to the tbb wheel's
    library folder, which ecos itself needs; nothing for our FMUs. Results: the
    CSV it writes into its working directory (one row per step, 6 significant
    digits). It does not remove the SSP it extracts (``ecos_ssp_*`` in the temp
    folder, here the private one).

    A native host needs FMUs made loadable by ``fmus.native_host.link_libpython``: the
    unlinked pythonfmu binary does not load there, and ecos then crashes on the
    null instance (SIGSEGV in fmi2SetupExperiment).
    """
    work.mkdir(parents=True, exist_ok=True)
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PYTHONHOME", "LD_PRELOAD", "VIRTUAL_ENV")}
    env["LD_LIBRARY_PATH"] = str(tbb_libdir())
    env["TMPDIR"] = str(work)
    done = subprocess.run([str(ecos_executable(work)), "simulate", "--path", str(ssp),
                           "--stepSize", repr(h), "--stopTime", repr(n * h),
                           "--noParallel", "-l", "warn"],
                          cwd=work, env=env, capture_output=True, text=True, timeout=300,
                          stdin=subprocess.DEVNULL)
    if done.returncode != 0:
        raise RuntimeError(f"ecos exit {done.returncode}: {done.stderr[-2000:]}")
    table = work / f"{ssp.stem}.csv"
    with open(table, newline="") as f:
        rows = list(csv.reader(f, skipinitialspace=True))
    head = [c.split("[")[0].strip() for c in rows[0]]
    j_time = head.index("time")
    # the first row is t = 0 (before the first step); the values have 6 digits
    data = [r for r in rows[1:] if r and float(r[j_time]) > h / 2]
    if not data:
        raise RuntimeError(f"ecos wrote no results: {done.stderr[-2000:]}")
    out = {}
    for label, (comp, var) in SIGNALS.items():
        j = head.index(f"{comp}::{var}")
        out[label] = np.array([float(r[j]) for r in data])
    return HostRun("ecos (command line)", version("ecospy"), out)


# --- fmu-manipulation-toolbox container, run by fmpy ----------------------------

def _fmucontainer(description: Path, h: float, work: Path) -> Path:
    exe = shutil.which("fmucontainer", path=os.pathsep.join(
        [str(Path(sys.executable).parent), os.environ.get("PATH", "")]))
    if exe is None:
        raise RuntimeError("fmucontainer not found (pip install fmu-manipulation-toolbox)")
    done = subprocess.run([exe, "-container", f"{description.name}:{h!r}",
                           "-fmu-directory", str(work)], cwd=work, capture_output=True,
                          text=True, timeout=300, stdin=subprocess.DEVNULL)
    fmu = work / f"{description.stem}.fmu"
    if done.returncode != 0 or not fmu.is_file():
        raise RuntimeError(f"fmucontainer failed: {(done.stdout + done.stderr)[-2000:]}")
    return fmu


def _run_container(fmu: Path, h: float, n: int, work: Path, host: str,
                   signals: dict) -> HostRun:
    from fmpy import read_model_description, simulate_fmu
    outputs = {v.name for v in read_model_description(str(fmu)).modelVariables
               if v.causality == "output"}
    wanted = {}
    for label, (comp, var) in signals.items():
        for name in (f"{comp}.{var}", var, f"{comp}_{var}"):
            if name in outputs:
                wanted[label] = name
                break
    if not {"midspan", "front", "rear"} <= set(wanted):
        raise RuntimeError(f"{fmu.name} exposes none of {sorted(set(signals) - set(wanted))}"
                           f" (its outputs: {sorted(outputs)})")
    with private_temp(work / "tmp"):
        result = simulate_fmu(str(fmu), stop_time=n * h, step_size=h, output_interval=h,
                              output=list(wanted.values()), fmi_type="CoSimulation")
    # row 0 is t = 0 (before the first step); rows 1..n are after each step
    return HostRun(host, version("fmu-manipulation-toolbox"),
                   {label: np.asarray(result[name], dtype=float)[1:n + 1]
                    for label, name in wanted.items()})


def run_container_ssp(ssp: Path, h: float, n: int, work: Path) -> HostRun:
    """``fmucontainer -container system.ssp`` -> one FMU, run by fmpy's
    ``simulate_fmu``. The container exposes the SSD's system connectors as its
    outputs (an SSP of ``export-ssp --system-outputs``) and does not read
    ParameterBindings."""
    work.mkdir(parents=True, exist_ok=True)
    local = work / ssp.name
    shutil.copy2(ssp, local)
    fmu = _fmucontainer(local, h, work)
    return _run_container(fmu, h, n, work, "fmucontainer(SSP) + fmpy", SYSTEM_SIGNALS)


def run_container_csv(fmus: dict, parameters: dict, connections, h: float, n: int,
                      work: Path) -> HostRun:
    """``fmucontainer -container vbi.csv`` from the FMUs ({component: path}): the
    toolbox's own description (LINK rules = ``connections``, OUTPUT rules, START
    rules = ``parameters``, {component: {name: value}}), run by fmpy's
    ``simulate_fmu``. The host is given the scenario explicitly, so this row does
    not depend on the SSD."""
    work.mkdir(parents=True, exist_ok=True)
    fmu_of = {}
    for comp, path in fmus.items():     # not "<comp>.fmu": the container's own output names
        fmu_of[comp] = f"{Path(path).stem}_{comp}.fmu"
        shutil.copy2(path, work / fmu_of[comp])
    rows = ["rule;from_fmu;from_port;to_fmu;to_port"]
    rows += [f"FMU;{f};;;" for f in fmu_of.values()]
    for src, out, dst, inp in connections:
        rows.append(f"LINK;{fmu_of[src]};{out};{fmu_of[dst]};{inp}")
    for label, (comp, var) in SIGNALS.items():
        rows.append(f"OUTPUT;{fmu_of[comp]};{var};;{comp}.{var}")
    for comp, values in parameters.items():
        for name, value in values.items():
            if value == "":
                continue            # the default; an empty START cell is refused
            text = ("true" if value else "false") if isinstance(value, bool) else \
                repr(value) if isinstance(value, float) else str(value)
            rows.append(f"START;{fmu_of[comp]};{name};{text};")
    description = work / "vbi.csv"
    description.write_text("\n".join(rows) + "\n")
    fmu = _fmucontainer(description, h, work)
    return _run_container(fmu, h, n, work, "fmucontainer(FMUs+START) + fmpy", SIGNALS)


# --- fmpy, the system as a user's script drives it ------------------------------

def run_fmpy_components(fmus: dict, parameters: dict, connections, signals: dict,
                        h: float, n: int, work: Path) -> HostRun:
    """FMUs ({component: path}) as ``fmpy.fmi2.FMU2Slave`` objects in a user's loop:
    the scenario's values set as parameters after instantiation, the connections
    ((source, output, target, input)) passed in initialisation mode until the
    algebraic chain (axle position -> road elevation -> contact force) has
    settled, then per step: read every connected output at t, set the inputs,
    ``doStep(t, h)`` on every FMU (Jacobi, constant extrapolation); ``signals``
    {label: (component, variable)} recorded after each step. Extracted FMUs
    live in ``work``."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    work.mkdir(parents=True, exist_ok=True)
    slaves, refs = {}, {}
    try:
        for comp, path in fmus.items():
            md = read_model_description(str(path))
            unzipped = extract(str(path), unzipdir=str(work / comp))
            refs[comp] = {v.name: v for v in md.modelVariables}
            s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, instanceName=comp,
                          modelIdentifier=md.coSimulation.modelIdentifier)
            s.instantiate()
            slaves[comp] = s
            s.setupExperiment(startTime=0.0)
            for name, value in parameters.get(comp, {}).items():
                v = refs[comp][name]
                {"Real": lambda: s.setReal([v.valueReference], [float(value)]),
                 "Integer": lambda: s.setInteger([v.valueReference], [int(value)]),
                 "Boolean": lambda: s.setBoolean([v.valueReference], [bool(value)]),
                 "String": lambda: s.setString([v.valueReference], [str(value)]),
                 }[v.type]()
            s.enterInitializationMode()
        wiring = [(slaves[a], refs[a][o].valueReference, slaves[b], refs[b][i].valueReference)
                  for a, o, b, i in connections]

        def transfer():
            values = [src.getReal([out])[0] for src, out, _, _ in wiring]
            for (_, _, dst, inp), value in zip(wiring, values):
                dst.setReal([inp], [value])

        for _ in range(3):   # the algebraic chain position -> elevation -> force
            transfer()
        for s in slaves.values():
            s.exitInitializationMode()
        watch = {label: (slaves[c], refs[c][v].valueReference)
                 for label, (c, v) in signals.items() if c in slaves}
        out = {label: np.empty(n) for label in watch}
        for k in range(n):
            transfer()
            for s in slaves.values():
                s.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            for label, (s, ref) in watch.items():
                out[label][k] = s.getReal([ref])[0]
        for s in slaves.values():
            s.terminate()
    finally:
        for s in slaves.values():
            s.freeInstance()
    return HostRun("fmpy (FMU2Slave loop)", version("fmpy"), out)
