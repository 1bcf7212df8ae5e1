"""The internals of fmpy and pythonfmu that the master's adapter modules rely on.

These tests fail loudly when a new version of either library changes them; the
adapters (``master/fmpy_adapter.py``, ``master/pythonfmu_adapter.py``) then need
a look, and their ``CHECKED_VERSIONS`` an update.
"""
from __future__ import annotations

import inspect

import pytest

from vbi_cosim.master import fmpy_adapter, pythonfmu_adapter


def test_fmpy_raw_functions_and_exception(strict_fmus, test_fmus, no_leaks):
    from vbi_cosim.master.fmu_slaves import FmuSlave, fmu_slave
    with FmuSlave(test_fmus["cosim_test_mass"], "A") as slave:
        for name in ("fmi2DoStep", "fmi2GetReal", "fmi2SetReal", "fmi2GetBooleanStatus",
                     "fmi2GetRealStatus"):
            fn = fmpy_adapter.raw_function(slave._fmu, name)
            assert callable(fn) and fn.argtypes, name
        assert len(fmpy_adapter.raw_function(slave._fmu, "fmi2DoStep").argtypes) == 4
    with fmu_slave(strict_fmus["Strict3"], "B") as slave:
        assert len(fmpy_adapter.raw_function(slave._fmu, "fmi3DoStep").argtypes) == 8
        slave.setup(0.0, 1.0)
        slave.enter_initialization()
        slave.exit_initialization()
        code, event, terminate, early, last = fmpy_adapter.fmi3_do_step(slave._fmu, 0.0, 0.5)
        assert (code, event, terminate, early, last) == (0, False, False, False, 0.5)
    exc = fmpy_adapter.call_exception()
    assert issubclass(exc, Exception) and "status" in inspect.signature(exc).parameters
    with pytest.raises(RuntimeError, match="no raw function 'fmi2Nothing'"):
        fmpy_adapter.raw_function(object(), "fmi2Nothing")


def test_fmpy_status_queries_on_a_strict_fmu(strict_fmus, no_leaks):
    from vbi_cosim.master.fmu_slaves import fmu_slave
    with fmu_slave(strict_fmus["Strict2"], "A") as slave:
        slave.setup(0.0, 1.0)
        slave.set_parameters({"stop_at": 0.5})
        slave.enter_initialization()
        slave.exit_initialization()
        raw = fmpy_adapter.raw_function(slave._fmu, "fmi2DoStep")
        assert raw(slave._fmu.component, 0.0, 0.5, 1) == 2                   # discard
        assert fmpy_adapter.fmi2_boolean_status(slave._fmu, fmpy_adapter.FMI2_TERMINATED) == (0, True)
        assert fmpy_adapter.fmi2_real_status(
            slave._fmu, fmpy_adapter.FMI2_LAST_SUCCESSFUL_TIME) == (0, 0.5)


def test_pythonfmu_state_methods():
    from pythonfmu import Fmi2Slave
    for name in pythonfmu_adapter.STATE_METHODS:
        assert callable(getattr(Fmi2Slave, name, None)), name
    import cosim_test_mass
    obj = cosim_test_mass.CosimTestMass(instance_name="A", resources=None, visible=False)
    obj.x = 0.25
    state = pythonfmu_adapter.get_state(obj)
    blob = pythonfmu_adapter.serialize_state(obj, state)
    obj.x = 1.0
    pythonfmu_adapter.set_state(obj, pythonfmu_adapter.deserialize_state(obj, blob))
    assert obj.x == 0.25


def test_pythonfmu_answers_terminated_after_every_discard(test_fmus, no_leaks):
    """The quirk behind ``pythonfmu_adapter.discard_is_failure``: after a
    discarded step (do_step returned False) a PythonFMU FMU says
    fmi2Terminated = true. If this test fails, PythonFMU changed and the
    adapter's rule must be revisited."""
    from vbi_cosim.master.fmu_slaves import FmuSlave
    with FmuSlave(test_fmus["cosim_test_failing"], "bad") as slave:
        slave.setup(0.0, 1.0)
        slave.set_parameters({"mode": 2, "fail_time": 0.1})
        slave.enter_initialization()
        slave.exit_initialization()
        raw = fmpy_adapter.raw_function(slave._fmu, "fmi2DoStep")
        assert raw(slave._fmu.component, 0.0, 0.1, 1) == 0
        assert fmpy_adapter.fmi2_boolean_status(slave._fmu, fmpy_adapter.FMI2_TERMINATED) == (0, False)
        assert raw(slave._fmu.component, 0.1, 0.1, 1) == 2
        assert fmpy_adapter.fmi2_boolean_status(slave._fmu, fmpy_adapter.FMI2_TERMINATED) == (0, True)
    assert pythonfmu_adapter.is_pythonfmu(slave.info.generation_tool)


def test_checked_versions_are_the_installed_ones():
    """Not a gate on versions, a reminder: the adapters say what they were
    checked against; the tests above say whether it still holds."""
    installed = (fmpy_adapter.version(), pythonfmu_adapter.version())
    checked = (fmpy_adapter.CHECKED_VERSIONS, pythonfmu_adapter.CHECKED_VERSIONS)
    if installed[0] not in checked[0] or installed[1] not in checked[1]:
        pytest.skip(f"installed fmpy {installed[0]}, pythonfmu {installed[1]}; adapters checked "
                    f"against {checked}: the internals tests decide")
