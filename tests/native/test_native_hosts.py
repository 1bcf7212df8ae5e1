"""The native FMUs in hosts without Python: a C host (compiled here against the
FMI headers) that dlopens the FMU's binary maps no libpython; the documented
example of ``docs/examples`` -- the vehicle FMU alone, driven by a prescribed
deck and road -- gives in C what it gives in fmpy (FMI 2.0 and 3.0) and what the
core's own vehicle subsystem gives on the same contact displacements; an FMU
compiled from its ``sources/`` alone runs as the one built here.

Slow (``VBI_SLOW=1``): the FMI 2.0 source build as well, and valgrind over
instantiate / step / rollback / free of every FMU of two scenarios (0 errors,
0 bytes definitely lost)."""
from __future__ import annotations

import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

from native_helpers import needs_gcc

pytestmark = needs_gcc
ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "docs" / "examples"
slow = pytest.mark.skipif(not os.environ.get("VBI_SLOW"), reason="slow: set VBI_SLOW=1")


def _compile(source: Path, out: Path) -> Path:
    from vbi_cosim.fmus.native.build import compiler, fmi_headers
    subprocess.run([compiler(), "-std=c99", "-O1", f"-I{fmi_headers()}", str(source), "-o",
                    str(out), "-ldl", "-lm"], check=True, capture_output=True)
    return out


def _extract(fmu: Path, folder: Path) -> Path:
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    return folder


def _csv(text: str) -> np.ndarray:
    return np.array([[float(x) for x in line.split(",")] for line in text.splitlines()[1:]
                     if line and not line.startswith("#")])


@pytest.fixture(scope="module")
def car(cases, tmp_path_factory):
    """The native default HalfCarVehicle (published names), FMI 2.0 and 3.0."""
    from vbi_cosim.fmus.native import system
    return tuple(system.build_default_fmus(cases["half-car-AB"],
                                           tmp_path_factory.mktemp(f"car{v}"), v)["vehicle"]
                 for v in "23")


def test_c_host_example_maps_no_libpython_and_equals_fmpy_and_the_core(car, tmp_path):
    import importlib.util
    fmu2, fmu3 = car
    host = _compile(EXAMPLES / "vehicle_host.c", tmp_path / "vehicle_host")
    folder = _extract(fmu2, tmp_path / "car")
    binary = folder / "binaries" / "linux64" / "HalfCarVehicle.so"
    needed = subprocess.run(["readelf", "-d", str(binary)], capture_output=True, text=True).stdout
    assert "libpython" not in needed and "NEEDED" in needed
    done = subprocess.run([str(host), str(folder), "1500", "0.001"], capture_output=True,
                          text=True, check=True)
    assert done.stdout.rstrip().endswith("# libpython mapped: no")
    c_rows = _csv(done.stdout)
    spec = importlib.util.spec_from_file_location("vehicle_host", EXAMPLES / "vehicle_host.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    for fmu in (fmu2, fmu3):
        assert np.array_equal(np.array(example.run(str(fmu), 1500, 0.001)), c_rows)
    # the independent truth: the core's vehicle subsystem on the same contact
    # displacements (deck + road under each wheel), Newmark from static equilibrium
    from vbi_cosim.core import presets, vehicle
    from vbi_cosim.core.newmark import NewmarkCoefficients
    from vbi_cosim.core.subsystems import VehicleSubsystem
    sub = VehicleSubsystem(vehicle.vehicle_model(presets.h20_44()), NewmarkCoefficients(1e-3))
    y = np.array([[example.deck(x) + example.road(x) for x in row[1:3]] for row in c_rows])
    state, forces = sub.initial_state(y[0]), []
    for k in range(len(c_rows)):
        if k:
            state = sub.step(state, y[k])
        forces.append(sub.contact_forces(state, y[k]))
    forces = np.array(forces)
    assert np.max(np.abs(forces - c_rows[:, 3:5])) < 1e-9 * np.max(np.abs(forces))


def _loop(tmp_path, version="2"):
    name = "fmu_loop.c" if version == "2" else "fmu_loop3.c"
    return _compile(Path(__file__).with_name(name), tmp_path / f"fmu_loop{version}")


def test_c_host_runs_every_fmu_of_a_truck_system_without_python(native_fmus, tmp_path):
    loop = _loop(tmp_path)
    for component, fmu in native_fmus("eu-5-axle", "2").items():
        folder = _extract(fmu, tmp_path / component)
        done = subprocess.run([str(loop), str(folder), "3", "200"], capture_output=True,
                              text=True)
        assert done.returncode == 0, done.stderr
        assert "ok" in done.stdout and "libpython mapped: no" in done.stdout, done.stdout


def _source_build(fmu: Path, tmp_path: Path, version: str):
    from fmpy.build import build_platform_binary
    folder = _extract(fmu, tmp_path / f"src{version}")
    shutil.rmtree(folder / "binaries")
    build_platform_binary(str(folder))
    rebuilt = tmp_path / f"rebuilt{version}.fmu"
    with zipfile.ZipFile(rebuilt, "w") as z:
        for path in sorted(folder.rglob("*")):
            if path.is_file():
                z.write(path, path.relative_to(folder).as_posix())
    return rebuilt


@pytest.mark.parametrize("version", ["3", pytest.param("2", marks=slow)])
def test_fmu_compiled_from_its_sources_alone_runs_as_the_built_one(car, tmp_path, version):
    """``sources/`` (FMI 3.0: with buildDescription.xml) compiled by fmpy's
    build_platform_binary (CMake) into a new binary: the vehicle example gives the
    same numbers with it."""
    import importlib.util
    fmu = car[0] if version == "2" else car[1]
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
    assert "sources/vbi_model.c" in names
    assert (version == "3") == ("sources/buildDescription.xml" in names)
    rebuilt = _source_build(fmu, tmp_path, version)
    spec = importlib.util.spec_from_file_location("vehicle_host", EXAMPLES / "vehicle_host.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    a = np.array(example.run(str(fmu), 300, 0.002))
    b = np.array(example.run(str(rebuilt), 300, 0.002))
    assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a))


@slow
@pytest.mark.parametrize("version", ["2", "3"])
def test_valgrind_instantiate_step_free_of_every_fmu(native_fmus, tmp_path, version):
    if shutil.which("valgrind") is None:
        pytest.skip("no valgrind")
    loop = _loop(tmp_path, version)
    for case in ("eu-5-axle", "bump-lift-off", "continuous-3"):
        for component, fmu in native_fmus(case, version).items():
            folder = _extract(fmu, tmp_path / f"{case}-{component}")
            done = subprocess.run(["valgrind", "--leak-check=full", "--error-exitcode=9",
                                   str(loop), str(folder), "2", "150"], capture_output=True,
                                  text=True)
            assert done.returncode == 0, (case, component, done.stderr[-2000:])
            assert "ERROR SUMMARY: 0 errors" in done.stderr
            assert "definitely lost" not in done.stderr or \
                "definitely lost: 0 bytes" in done.stderr


def test_bench_c_host_measures_each_native_fmu(native_fmus, tmp_path):
    """The bench's C host (fmus/native/bench_host.c) runs every native FMU of the
    half-car's system and reports a step cost (the whole side-by-side table:
    ``python -m vbi_cosim.fmus.native.bench``)."""
    from vbi_cosim.fmus.native import bench
    for component, fmu in native_fmus("half-car-AB", "2").items():
        folder = _extract(fmu, tmp_path / component)
        done = subprocess.run([str(bench.c_host()), str(folder), "2000", "0.001"],
                              capture_output=True, text=True, check=True)
        cost = float(done.stdout.split()[0])
        assert 0.0 < cost < 100.0, (component, done.stdout)
