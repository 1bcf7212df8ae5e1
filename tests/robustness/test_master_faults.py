"""Fault injection in the co-simulation master: a slave that raises, returns
fmi2Discard or fmi2Error, or outputs NaN/inf at a chosen step (also the very first);
a Jacobi run that goes unstable; an iterated coupling that cannot converge. Every
case ends the run with success False and a message naming the component, the FMI
function, the time and (for outputs) the variable; the recorded results stay finite.

Figures: 5 fault modes x 2 steps x 3 couplings x 2 slave kinds = 60 injected faults,
plus 3 unstable and 1 non-convergent runs.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).parent
for folder in (HERE / "slaves", HERE.parent / "master" / "slaves"):
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))

import cosim_test_mass  # noqa: E402
import cosim_test_spring_mass  # noqa: E402
import robust_fault_slave  # noqa: E402

TWO_MASS = dict(m1=1.0, k1=10.0, c1=0.1, m2=2.0, k2=5.0, c2=0.2, kc=20.0, x10=0.01)
H = 0.1


@pytest.fixture(scope="module")
def fault_fmu(tmp_path_factory):
    from pythonfmu.builder import FmuBuilder
    out = tmp_path_factory.mktemp("robust_fmus")
    return Path(FmuBuilder.build_FMU(HERE / "slaves" / "robust_fault_slave.py", dest=out,
                                     canGetAndSetFMUstate=True, canSerializeFMUstate=True))


def two_mass(p=TWO_MASS):
    from vbi_cosim.master import System
    return (System()
            .add("A", slave_class=cosim_test_mass.CosimTestMass,
                 m=p["m1"], k=p["k1"], c=p["c1"], x0=p["x10"])
            .add("B", slave_class=cosim_test_spring_mass.CosimTestSpringMass,
                 m=p["m2"], k=p["k2"], c=p["c2"], kc=p["kc"])
            .connect("A.x", "B.x_in").connect("B.F", "A.F"))


EXPECT = {1: ("fmi2DoStep", "injected exception"), 2: ("fmi2DoStep", "fmi2Discard"),
          3: ("fmi2GetReal", "y = nan"), 4: ("fmi2GetReal", "y = inf"),
          5: ("fmi2DoStep", "injected fmi2Error")}


# The FMU (fmpy) cases crash the host process (see test_fmu_faults_leave_the_host_alive),
# so they run in a child process of their own.
IN_CHILD = os.environ.get("VBI_ROBUST_FMU_CHILD") == "1"


@pytest.mark.parametrize("kind", ["fmu"] if IN_CHILD else ["in-process"])
@pytest.mark.parametrize("coupling", ["jacobi", "gauss-seidel", "iterative"])
@pytest.mark.parametrize("fail_step", [0, 4])
@pytest.mark.parametrize("mode", sorted(EXPECT))
def test_injected_fault_stops_the_run_cleanly(fault_fmu, kind, coupling, fail_step, mode):
    from vbi_cosim.master import simulate
    from vbi_cosim.master.diagnostics import live_instances
    system = two_mass().add("bad", fault_fmu if kind == "fmu" else None,
                            slave_class=robust_fault_slave.RobustFaultSlave,
                            mode=mode, fail_step=fail_step).connect("A.x", "bad.u")
    r = simulate(system, step=H, stop_time=1.0, coupling=coupling, prefer=kind)
    function, text = EXPECT[mode]
    assert not r.success
    err = r.info["error"]
    assert err["component"] == "bad" and err["function"] == function, err
    assert "bad" in r.message and function in r.message and " t = " in r.message
    where = r.message + " ".join(err.get("log", []))
    assert text in where, where
    # the failing step starts at t = fail_step H (outputs are checked at its end)
    expected_t = fail_step * H + (H if mode in (3, 4) else 0.0)
    assert err["time"] == pytest.approx(expected_t)
    assert len(r.t) >= 1 and r.t[-1] <= expected_t + 1e-12
    for name in r.keys():
        assert np.all(np.isfinite(r[name])), name
    assert live_instances() == []


@pytest.mark.parametrize("coupling", ["jacobi", "gauss-seidel"])
def test_unstable_explicit_coupling_is_reported_with_time_and_variable(coupling):
    from vbi_cosim.master import simulate
    r = simulate(two_mass(dict(TWO_MASS, kc=2000.0)), step=0.05, stop_time=20.0,
                 coupling=coupling, prefer="in-process")
    assert not r.success
    assert "diverged" in r.message and " t = " in r.message
    assert any(f"{v} = " in r.message for v in ("F", "x", "v", "x_in")), r.message
    assert r.t[-1] < 20.0
    for name in r.keys():
        assert np.all(np.isfinite(r[name])), name


def test_unstable_jacobi_is_stopped_early():
    from vbi_cosim.master import simulate
    r = simulate(two_mass(dict(TWO_MASS, kc=2000.0)), step=0.05, stop_time=20.0,
                 coupling="jacobi", prefer="in-process")
    assert not r.success and r.t[-1] < 2.0
    assert np.max(np.abs(r["A.x"])) < 1e4


def test_iterated_coupling_that_cannot_converge_is_reported():
    from vbi_cosim.master import simulate
    r = simulate(two_mass(dict(TWO_MASS, kc=2000.0)), step=0.05, stop_time=1.0,
                 coupling="iterative", prefer="in-process")
    assert not r.success
    assert "did not converge" in r.message and "->" in r.message      # names the link
    assert " t = " in r.message


def test_fmu_faults_leave_the_host_alive():
    env = dict(os.environ, VBI_ROBUST_FMU_CHILD="1")
    p = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                        "-p", "no:xdist", str(Path(__file__)), "-k",
                        "test_injected_fault_stops_the_run_cleanly"],
                       env=env, capture_output=True, text=True, timeout=300,
                       stdin=subprocess.DEVNULL)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
