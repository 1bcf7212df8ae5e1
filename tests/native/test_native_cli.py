"""The native builds through the installed entry point: ``vbi-cosim build-fmus
--native`` of a scenario file writes FMUs that carry it (FMI 2.0 and 3.0), and
``vbi-cosim export-ssp --native`` of the 5-axle truck run by ``vbi-cosim
run-ssp --coupling iterative`` is the monolithic solver of the same file."""
from __future__ import annotations

import subprocess
import sys
import zipfile

import numpy as np

from native_helpers import needs_gcc, rel_error

pytestmark = needs_gcc

TRUCK = ('[vehicle]\npreset = "eu-5-axle"\n[bridge]\nmodes = 4\nelements = 20\n'
         '[road]\napproach = 3.0\nclass = "A-B"\nseed = 3\n'
         "[run]\ntime_step = 0.01\nspeed_kmh = 100.0\n")


def _cli():
    return [sys.executable, "-m", "vbi_cosim.cli.main"]


def test_build_fmus_native_of_a_config_file(tmp_path):
    from fmpy import read_model_description
    cfg = tmp_path / "truck.toml"
    cfg.write_text(TRUCK)
    for version in ("2", "3"):
        out = tmp_path / f"fmi{version}"
        done = subprocess.run(_cli() + ["build-fmus", "--native", "--fmi-version", version,
                                        "--config", str(cfg), "--out", str(out)],
                              capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stderr
        assert f"built (native, FMI {version}.0)" in done.stdout
        fmus = sorted(p.name for p in out.glob("*.fmu"))
        assert fmus == ["ModalBridge_bridge.fmu", "PlanarVehicle_vehicle.fmu",
                        "RoadProfile_road.fmu"]
        md = read_model_description(str(out / fmus[1]))
        assert md.fmiVersion == f"{version}.0"
        with zipfile.ZipFile(out / fmus[1]) as z:
            platform = "linux64" if version == "2" else "x86_64-linux"
            assert f"binaries/{platform}/PlanarVehicle.so" in z.namelist()
    done = subprocess.run(_cli() + ["build-fmus", "--config", str(cfg)], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode != 0 and "options of --native" in done.stderr
    done = subprocess.run(_cli() + ["build-fmus", "--native", "--preset", "no-such",
                                    "--out", str(tmp_path / "x")], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 2 and "no-such" in done.stderr and "Traceback" not in done.stderr


def test_export_ssp_native_and_run_ssp_are_the_monolithic_solver(tmp_path):
    from vbi_cosim.config import resolve_scenario
    from vbi_cosim.solvers import solve
    cfg = tmp_path / "truck.toml"
    cfg.write_text(TRUCK)
    ssp = tmp_path / "truck.ssp"
    done = subprocess.run(_cli() + ["export-ssp", "--native", "--config", str(cfg), "--out",
                                    str(ssp)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    with zipfile.ZipFile(ssp) as z:
        with zipfile.ZipFile(z.open("resources/PlanarVehicle_vehicle.fmu")) as fmu:
            assert "resources/vbi_native.dat" in fmu.namelist()
    done = subprocess.run(_cli() + ["run-ssp", str(ssp), "--coupling", "iterative",
                                    "--tolerance", "1e-12", "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    data = np.genfromtxt(tmp_path / "out" / "timeseries.csv", delimiter=",", names=True)
    mono = solve(resolve_scenario(str(cfg)), "monolithic")
    assert np.allclose(data["t_s"], mono.t, rtol=0, atol=1e-12)
    assert rel_error(data["bridgemidspan_deflection_m"], mono["midspan_displacement"]) < 1e-8
    for i in range(1, 6):
        assert rel_error(data[f"vehicleaxle{i}_contact_force_N"], mono[f"axle{i}_force"]) < 1e-8
