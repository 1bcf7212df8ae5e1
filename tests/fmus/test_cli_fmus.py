"""build-fmus and export-ssp through the installed entry point."""
import os
import subprocess
import zipfile

import pytest
from entry_point import VBI_COSIM

EXE = VBI_COSIM
pytestmark = pytest.mark.skipif(EXE is None, reason="vbi-cosim not installed")


def test_build_fmus_up_to_date_and_export_ssp(built, tmp_path):
    folder = next(iter(built.values())).parent
    done = subprocess.run([EXE, "build-fmus", "--out", str(folder)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0 and "up to date" in done.stdout
    out = tmp_path / "system.ssp"
    done = subprocess.run([EXE, "export-ssp", "--out", str(out), "--fmu-dir", str(folder)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    names = set(zipfile.ZipFile(out).namelist())
    assert names == {"SystemStructure.ssd", "resources/PlanarVehicle_vehicle.fmu",
                     "resources/ModalBridge_bridge.fmu", "resources/RoadProfile_road.fmu"}
    ssd = zipfile.ZipFile(out).read("SystemStructure.ssd").decode()
    assert 'name="body1_mass"' in ssd and "org.openmodelica" in ssd
    assert "ssd:DefaultExperiment" in ssd


def test_export_ssp_bad_input_is_one_line_exit_2(tmp_path):
    done = subprocess.run([EXE, "export-ssp", "--out", str(tmp_path / "x.zip")],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    done = subprocess.run([EXE, "export-ssp", "--config", str(tmp_path / "none.toml"),
                           "--out", str(tmp_path / "x.ssp")],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "Traceback" not in done.stderr


@pytest.mark.parametrize("where", ["unwritable", "under a file"])
def test_export_ssp_an_out_it_cannot_write_is_one_line_naming_out(tmp_path, where):
    """Before: ``[Errno 2] ... '/proc/.x.ssp.partial'`` (an internal name) and
    ``[Errno 17] File exists: 'afile'``."""
    (tmp_path / "afile").write_text("")
    out = "/proc/x.ssp" if where == "unwritable" else str(tmp_path / "afile" / "x.ssp")
    done = subprocess.run([EXE, "export-ssp", "--out", out], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "--out" in lines[0] and ".partial" not in lines[0], lines
    assert "Errno" not in lines[0] and "Traceback" not in done.stderr


def test_scenario_options_are_the_shared_ones_and_say_no_false_default():
    for command in ("export-ssp", "validate"):
        done = subprocess.run([EXE, command, "--help"], capture_output=True, text=True,
                              timeout=60)
        assert done.returncode == 0
        text = " ".join(done.stdout.split())
        assert "--config FILE.toml scenario file; its sections override the preset's" in text
        assert "--vehicle NAME" in text, command
        config_help = text.split("--config FILE.toml", 2)[-1].split("--preset")[0]
        assert "default: teesta" not in config_help, (command, config_help)


def test_export_ssp_for_a_native_host_packs_fmus_linked_to_libpython(built, tmp_path):
    import sysconfig

    from vbi_cosim.fmus.native_host import patchelf_command
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        pytest.skip("needs a shared-library build of CPython")
    folder = next(iter(built.values())).parent
    out = tmp_path / "native.ssp"
    done = subprocess.run([EXE, "export-ssp", "--native-host",
                           "--fmu-dir", str(folder), "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    with zipfile.ZipFile(out) as z:
        packed = z.read("resources/ModalBridge_bridge.fmu")
    cached = folder / "ModalBridge_bridge.fmu"
    assert packed != cached.read_bytes()                    # the cache is left as it was
    fmu = tmp_path / "ModalBridge.fmu"
    fmu.write_bytes(packed)
    so = tmp_path / "ModalBridge.so"
    so.write_bytes(zipfile.ZipFile(fmu).read("binaries/linux64/ModalBridge.so"))
    needed = subprocess.run([patchelf_command(), "--print-needed", str(so)], check=True,
                            capture_output=True, text=True).stdout.split()
    assert sysconfig.get_config_var("INSTSONAME") in needed


def test_relative_folders_work_for_build_fmus_and_export_ssp(tmp_path):
    env = dict(os.environ, VBI_COSIM_FMU_CACHE=str(tmp_path / "unused-cache"))
    built = subprocess.run([EXE, "build-fmus", "--out", "rel"], cwd=tmp_path, env=env,
                           capture_output=True, text=True, timeout=300)
    assert built.returncode == 0, built.stderr
    assert sorted(p.name for p in (tmp_path / "rel").glob("*.fmu")) == [
        "HalfCarVehicle.fmu", "ModalBridge.fmu", "RoadProfile.fmu"]
    assert not (tmp_path / "unused-cache").exists()
    done = subprocess.run([EXE, "export-ssp", "--fmu-dir", "rel", "--out", "x.ssp"],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert zipfile.is_zipfile(tmp_path / "x.ssp")
