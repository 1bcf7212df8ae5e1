"""The FMUs' processes exit cleanly: no use after free in pythonfmu's binary.

pythonfmu 0.7.0's library releases its interpreter guard twice at exit (see
``fmus.pythonfmu_binary``); glibc then aborts some runs at random ("corrupted
double-linked list", exit status 134). valgrind sees the invalid access in every
run, so it is the deterministic check; the loops are the user's view of it.
"""
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from vbi_cosim.fmus import pythonfmu_binary
from entry_point import VBI_COSIM

CHILD = textwrap.dedent("""
    import sys
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    for path in sys.argv[1:]:
        md = read_model_description(path)
        slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                          modelIdentifier=md.coSimulation.modelIdentifier,
                          instanceName="x")
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slave.doStep(0.0, 1e-3)
        slave.terminate()
        slave.freeInstance()
    print("done")
""")

LOOPS = int(os.environ.get("VBI_EXIT_LOOPS", "8"))
"""Runs per loop test (the note's full counts came from VBI_EXIT_LOOPS=500)."""


def _errors_in_fmu_binaries(valgrind_log: str) -> list[str]:
    """valgrind error records with a frame in an FMU's binaries/ folder."""
    records = valgrind_log.split("==\n")
    return [r for r in records if "/binaries/linux64/" in r
            and ("Invalid" in r or "free'd" in r or "uninitialised" in r)]


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind not installed")
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Linux binary defect")
def test_valgrind_sees_no_invalid_access_in_the_fmu_binaries(built, built_planar, tmp_path):
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    env = dict(os.environ, PYTHONMALLOC="malloc")
    run = subprocess.run(["valgrind", "--num-callers=12", sys.executable, str(script),
                          *map(str, built.values()), str(built_planar[1])],
                         capture_output=True, text=True, env=env, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "done" in run.stdout
    bad = _errors_in_fmu_binaries(run.stderr)
    assert not bad, bad[0]


def test_the_binary_still_exports_the_function_relied_on(built, tmp_path):
    import ctypes
    import zipfile

    import pythonfmu
    assert pythonfmu.__version__ == pythonfmu_binary.CHECKED_VERSION
    with zipfile.ZipFile(built["ModalBridge"]) as z:
        z.extract("binaries/linux64/ModalBridge.so", tmp_path)
    library = ctypes.CDLL(str(tmp_path / "binaries/linux64/ModalBridge.so"))
    assert library.finalizePythonInterpreter


def test_release_is_registered_only_for_a_loaded_binary(built, tmp_path):
    # not loaded in this process: nothing to release; in process: no binary
    assert not pythonfmu_binary.release_state_before_exit(tmp_path / "resources",
                                                          "ModalBridge")
    assert not pythonfmu_binary.release_state_before_exit(None, "ModalBridge")


def _count_failures(commands: list[list[str]], cwd: Path) -> dict[int, int]:
    codes: dict[int, int] = {}
    for command in commands:
        run = subprocess.run(command, capture_output=True, text=True, cwd=cwd, timeout=300)
        codes[run.returncode] = codes.get(run.returncode, 0) + 1
    return codes


@pytest.fixture(scope="module", params=["half-car", "five-axle"])
def ssp(request, tmp_path_factory, built):
    """(SSP, runs): the SSP of the half-car (HalfCarVehicle) and of the 5-axle
    truck (PlanarVehicle), both without system outputs (libcosim reads them too).
    The 5-axle loops run an eighth of LOOPS (at least 1): valgrind, above, is the
    deterministic check of its binary; the loops are the user's view."""
    if request.param == "five-axle":
        return request.getfixturevalue("five_axle_ssp")[1], max(1, LOOPS // 8)
    out = tmp_path_factory.mktemp("ssp") / "system.ssp"
    from vbi_cosim.fmus.ssp_export import write_ssp
    from vbi_cosim.core import presets
    write_ssp(out, presets.teesta())
    return out, LOOPS


def test_run_ssp_never_aborts_at_exit(ssp, tmp_path):
    ssp, loops = ssp
    exe = VBI_COSIM
    assert exe, "the vbi-cosim command is not installed"
    commands = [[exe, "run-ssp", str(ssp), "--stop-time", "0.5", "--step", "0.01",
                 "--out", str(tmp_path / ("o" * (1 + i)))] for i in range(loops)]
    assert _count_failures(commands, tmp_path) == {0: loops}


def test_libcosim_and_freed_executions_never_abort_at_exit(ssp, tmp_path):
    ssp, loops = ssp
    pytest.importorskip("libcosimpy")
    libcosim = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(Path(__file__).resolve().parent)!r})
        from libcosim_run import run_ssp
        run_ssp({str(ssp)!r}, step=0.01, stop_time=0.5)
    """)
    freed = textwrap.dedent(f"""
        from vbi_cosim.master import Execution, load_ssp
        def run():
            return Execution(load_ssp({str(ssp)!r}), step=0.01, stop_time=0.5,
                             coupling="jacobi").run().success
        assert run()
    """)
    commands = [[sys.executable, "-c", code] for code in (libcosim, freed)
                for _ in range(loops)]
    assert _count_failures(commands, tmp_path) == {0: 2 * loops}
