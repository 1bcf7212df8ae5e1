"""A failing slave stops the run with an error naming component, FMI function,
time and log; results up to the failure are kept; nothing is left alive."""
from __future__ import annotations

import numpy as np
import pytest

import cosim_test_failing
from master_two_mass import two_mass_system

MODES = {1: ("fatal", "about to raise at t = 0.3"), 2: ("discard", "deliberate fmi2Discard"),
         3: ("output check", "non-finite output: y = nan")}


def _failing_system(fmus, mode, fail_time=0.3):
    sys_ = two_mass_system(fmus)
    return sys_.add("bad", fmus["cosim_test_failing"] if fmus else None,
                    slave_class=cosim_test_failing.CosimTestFailing,
                    mode=mode, fail_time=fail_time).connect("A.x", "bad.u")


@pytest.fixture
def count_free(monkeypatch):
    """Counts fmpy FMU2Slave instantiate / fmi2FreeInstance calls."""
    import functools

    from fmpy.fmi2 import FMU2Slave
    calls = {"instantiate": 0, "free": 0}
    inst, free = FMU2Slave.instantiate, FMU2Slave.fmi2FreeInstance

    @functools.wraps(inst)  # fmpy reads the signature of its fmi2* methods
    def counting_inst(self, *a, **k):
        calls["instantiate"] += 1
        return inst(self, *a, **k)

    @functools.wraps(free)
    def counting_free(self, c):
        calls["free"] += 1
        return free(self, c)
    monkeypatch.setattr(FMU2Slave, "instantiate", counting_inst)
    monkeypatch.setattr(FMU2Slave, "fmi2FreeInstance", counting_free)
    return calls


@pytest.mark.parametrize("prefer", ["fmu", "in-process"])
@pytest.mark.parametrize("coupling", ["jacobi", "iterative"])
@pytest.mark.parametrize("mode", [1, 2, 3])
def test_failure_stops_run_and_frees_everything(test_fmus, prefer, coupling, mode, count_free,
                                                no_leaks):
    from vbi_cosim.master import simulate
    status, text = MODES[mode]
    r = simulate(_failing_system(test_fmus, mode), step=0.1, stop_time=1.0, coupling=coupling,
                 prefer=prefer)
    assert not r.success and r.status == -1
    err = r.info["error"]
    assert err["component"] == "bad"
    assert err["function"] == ("fmi2GetReal" if mode == 3 else "fmi2DoStep")
    assert err["time"] == pytest.approx(0.3 if mode != 3 else 0.4)
    assert f"bad: {err['function']} failed at t = " in r.message
    assert status in r.message and text in r.message
    if mode == 2:
        assert any("deliberate fmi2Discard" in line for line in err["log"])
    if mode == 1 and prefer == "in-process":
        assert "RuntimeError: deliberate failure" in r.message
    # results up to the last complete communication point are kept
    assert np.allclose(r.t, [0.0, 0.1, 0.2, 0.3][: len(r.t)]) and len(r.t) == 4
    assert np.isfinite(r["A.x"]).all()
    if prefer == "fmu":
        from vbi_cosim.master.diagnostics import withheld_instances
        assert count_free["instantiate"] == 3
        if mode == 1:  # PythonFMU 0.7 after a Python exception: free withheld (segfaults)
            assert count_free["free"] == 2 and withheld_instances()[-1] == "bad"
        else:
            assert count_free["free"] == 3


def test_bad_parameter_fails_in_initialisation(test_fmus, no_leaks):
    """Before the time loop nothing ran: run() raises the FMU's own error
    (not a later cleanup call's) after freeing every instance."""
    from vbi_cosim.master import CosimError, simulate
    sys_ = two_mass_system(test_fmus).with_parameters("A", m=-1.0)
    with pytest.raises(CosimError, match="A: fmi2ExitInitializationMode failed at t = 0 s") as info:
        simulate(sys_, step=0.1, stop_time=1.0)
    assert any("m must be > 0" in line for line in info.value.log)


def test_unsafe_archive_refused(tmp_path, no_leaks):
    import zipfile
    from vbi_cosim.master import FmuSlave
    evil = tmp_path / "evil.fmu"
    with zipfile.ZipFile(evil, "w") as zf:
        zf.writestr("modelDescription.xml", "<x/>")
        zf.writestr("../escaped.txt", "gotcha")
    with pytest.raises(ValueError, match="unsafe entry"):
        FmuSlave(evil, "evil", unzip_dir=tmp_path / "out")
    assert not (tmp_path / "escaped.txt").exists()
    assert not (tmp_path / "out" / "modelDescription.xml").exists()


def _stubborn(name, fail_step_at=None):
    """A function slave whose fmi2Terminate fails (and, optionally, whose step
    fails at a time), to see which error the run reports."""
    from vbi_cosim.master import CosimError, FunctionSlave

    class Stubborn(FunctionSlave):
        def do_step(self, t, h):
            if fail_step_at is not None and t >= fail_step_at - 1e-12:
                self._fail("fmi2DoStep", "the real failure", "error", time=t)
            super().do_step(t, h)

        def _terminate(self):
            raise CosimError(self.name, "fmi2Terminate", self.time, "cleanup failure",
                             status="error")
    return Stubborn(name, [], ["y"], lambda u: [1.0])


def test_cleanup_failure_never_replaces_the_first_error(no_leaks):
    from vbi_cosim.master import System, simulate
    failing = System().add("f", factory=lambda n: _stubborn(n, fail_step_at=0.2))
    r = simulate(failing, step=0.1, stop_time=1.0)
    assert not r.success and r.info["error"]["function"] == "fmi2DoStep"
    assert "the real failure" in r.message and r.t.tolist() == [0.0, 0.1, 0.2]
    assert "cleanup_errors" not in r.info      # f failed with error: no fmi2Terminate on it
    two = (System().add("g", factory=_stubborn)
           .add("f", factory=lambda n: _stubborn(n, fail_step_at=0.2)))
    r = simulate(two, step=0.1, stop_time=1.0)
    assert "the real failure" in r.message
    assert r.info["cleanup_errors"] == ["g: fmi2Terminate failed at t = 0.3 s (status error): "
                                        "cleanup failure"]
    # nothing else failed: the cleanup failure is the run's error
    r = simulate(System().add("g", factory=_stubborn), step=0.1, stop_time=0.2)
    assert not r.success and r.info["error"]["function"] == "fmi2Terminate"
