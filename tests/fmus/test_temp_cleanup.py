"""No extracted FMU or SSP is left in the temporary folder: after a run, a failed
run, or a Ctrl-C. Each child gets a temporary folder of its own (TMPDIR) that
the test lists before and after."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from vbi_cosim.fmus.ssp_export import write_ssp
from vbi_cosim.core import presets
from entry_point import VBI_COSIM

EXE = VBI_COSIM


@pytest.fixture(scope="module")
def ssp(built, tmp_path_factory):
    return write_ssp(tmp_path_factory.mktemp("ssp") / "system.ssp", presets.teesta())


def _child_env(tmp):
    tmp.mkdir()
    return dict(os.environ, TMPDIR=str(tmp))


@pytest.mark.skipif(EXE is None, reason="vbi-cosim not installed")
def test_run_ssp_leaves_nothing(ssp, tmp_path):
    env = _child_env(tmp_path / "tmp")
    done = subprocess.run([EXE, "run-ssp", str(ssp), "--stop-time", "0.05", "--step", "0.01",
                           "--out", str(tmp_path / "out")],
                          env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert sorted(os.listdir(tmp_path / "tmp")) == []


def test_a_failed_run_through_the_api_leaves_nothing(ssp, tmp_path):
    env = _child_env(tmp_path / "tmp")
    code = textwrap.dedent(f"""
        from vbi_cosim.master import Execution, load_ssp
        system = load_ssp({str(ssp)!r}).with_parameters("vehicle", body_mass=-1.0)
        result = None
        try:
            result = Execution(system, step=0.01, stop_time=0.05).run()
        except Exception as exc:
            print("raised", type(exc).__name__)
        else:
            print("returned", result.success)
    """)
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "raised" in done.stdout or "returned False" in done.stdout, done.stdout
    assert sorted(os.listdir(tmp_path / "tmp")) == []


@pytest.mark.skipif(EXE is None, reason="vbi-cosim not installed")
def test_ctrl_c_leaves_nothing(ssp, tmp_path):
    env = _child_env(tmp_path / "tmp")
    child = subprocess.Popen([EXE, "run-ssp", str(ssp), "--stop-time", "60", "--step",
                              "0.001", "--out", str(tmp_path / "out")],
                             env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    deadline = time.monotonic() + 120
    while not any(os.scandir(tmp_path / "tmp")) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert any(os.scandir(tmp_path / "tmp")), "the run never extracted anything"
    time.sleep(1.0)                                    # well into the time loop
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=120)
    assert child.returncode != 0
    assert sorted(os.listdir(tmp_path / "tmp")) == [], err[-2000:]


def test_a_slave_removes_its_extraction_when_freed(built):
    from vbi_cosim.master.fmu_slaves import FmuSlave
    slave = FmuSlave(built["ModalBridge"], "bridge")
    folder = slave.unzip_dir
    assert (folder / "modelDescription.xml").is_file()
    slave.free()
    assert not folder.exists()


def test_a_folder_given_for_the_extraction_is_kept(built, tmp_path):
    from vbi_cosim.master.fmu_slaves import FmuSlave
    slave = FmuSlave(built["ModalBridge"], "bridge", unzip_dir=tmp_path / "mine")
    slave.free()
    assert (tmp_path / "mine" / "modelDescription.xml").is_file()
