"""The general master on strictly standard FMUs of our own (FMI 2.0 and 3.0, in C):
hand-computed values for every variable type, the FMI state machine on every
path, the first error surfacing, termination requests, defaults, bounds."""
from __future__ import annotations

import numpy as np
import pytest

import strict_build

MODELS = ("Strict2", "Strict3")
INT = {"Strict2": "Integer", "Strict3": "Int32"}


@pytest.fixture
def count_calls(monkeypatch):
    """Counts fmpy instantiations (FMI 2.0 and 3.0) to prove 'before any FMU call'."""
    import functools

    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave
    calls = {"instantiate": 0}
    for cls in (FMU2Slave, FMU3Slave):
        original = cls.instantiate

        def counting(self, *a, _original=original, **k):
            calls["instantiate"] += 1
            return _original(self, *a, **k)
        monkeypatch.setattr(cls, "instantiate", functools.wraps(original)(counting))
    return calls


@pytest.mark.parametrize("model", MODELS)
def test_every_type_recorded_with_hand_computed_values(strict_fmus, model, no_leaks):
    """No step or stop time given: both from the FMU's DefaultExperiment (0.1 s, 1 s)."""
    from vbi_cosim.master import System, simulate
    system = System().add("A", strict_fmus[model], k=2.0, level=3, u=0.5, n_in=4,
                          b_in=True, s_in="hi")
    r = simulate(system)
    assert r.success and r.status == 0 and r.message == "completed"
    assert r.info["experiment_source"]["stepSize"] == "the DefaultExperiment of A"
    n = np.arange(11)
    assert np.array_equal(r.t, 0.1 * n) and r.t[-1] == 1.0           # t = t0 + n h
    assert np.array_equal(r["A.y"], np.full(11, 1.0))                 # k u
    assert np.allclose(r["A.x"], 0.5 * 0.1 * n, rtol=0, atol=1e-15)  # sum of h u
    assert r["A.n_out"].dtype == np.int64 and np.array_equal(r["A.n_out"], np.full(11, 11))
    assert r["A.b_out"].dtype == bool and not r["A.b_out"].any()
    assert list(r["A.s_out"]) == ["hi!"] * 11
    assert np.array_equal(r["A.steps"], n)
    if model == "Strict3":
        assert r["A.big"].dtype == np.int64 and np.array_equal(r["A.big"], n * 10_000_000_000)
        assert np.array_equal(r["A.f32"], np.full(11, 1.0))
        assert list(r["A.blob_out"]) == [b""] * 11
    assert "cleanup_errors" not in r.info


@pytest.mark.parametrize("coupling", ["jacobi", "gauss-seidel", "iterative"])
@pytest.mark.parametrize("first,second", [("Strict2", "Strict3"), ("Strict3", "Strict2")])
def test_mixed_fmi2_fmi3_chain_of_every_type(strict_fmus, first, second, coupling, no_leaks):
    """A feeds B through a Real, an integer, a Boolean and a String connection.
    A's outputs are constant (y = 2 * 0.5 = 1, n_out = 2*4 + 1 = 9, b_out = True,
    s_out = "hi!"), so every scheme gives B the exact values from t0 on."""
    from vbi_cosim.master import System, simulate
    system = (System()
              .add("A", strict_fmus[first], k=2.0, u=0.5, n_in=4, s_in="hi")
              .add("B", strict_fmus[second], k=3.0, level=2)
              .connect("A.y", "B.u").connect("A.n_out", "B.n_in")
              .connect("A.b_out", "B.b_in").connect("A.s_out", "B.s_in"))
    r = simulate(system, stop_time=0.5, coupling=coupling)
    assert r.success, r.message
    assert np.array_equal(r.t[[0, -1]], [0.0, 0.5]) and len(r.t) == 6
    assert np.array_equal(r["B.y"], np.full(6, 3.0))                    # 3 * 1
    assert np.allclose(r["B.x"], 0.1 * np.arange(6), rtol=0, atol=1e-15)
    assert np.array_equal(r["B.n_out"], np.full(6, 2 * 9 + 2))
    assert not r["B.b_out"].any()
    assert list(r["B.s_out"]) == ["hi!!"] * 6
    if coupling == "iterative":       # rollback through fmi2/fmi3 Get/SetFMUstate
        assert r.info["iterations"]["max"] <= 3
    assert "cleanup_errors" not in r.info


@pytest.mark.parametrize("coupling", ["jacobi", "iterative"])
def test_binary_connection_fmi3(strict_fmus, coupling, no_leaks):
    """blob_out is blob_in reversed: b"abc" -> A -> b"cba" -> B -> b"abc"."""
    from vbi_cosim.master import System, simulate
    system = (System().add("A", strict_fmus["Strict3"], blob_in=b"abc")
              .add("B", strict_fmus["Strict3"]).connect("A.blob_out", "B.blob_in"))
    r = simulate(system, stop_time=0.3, coupling=coupling)
    assert r.success, r.message
    assert list(r["A.blob_out"]) == [b"cba"] * 4 and list(r["B.blob_out"]) == [b"abc"] * 4


def test_missing_binary_raises_naming_component_and_function(strict_fmus, tmp_path, no_leaks):
    import zipfile

    from vbi_cosim.master import CosimError, System, simulate
    empty = tmp_path / "NoBinary.fmu"
    with zipfile.ZipFile(strict_fmus["Strict2"]) as src, zipfile.ZipFile(empty, "w") as dst:
        dst.writestr("modelDescription.xml", src.read("modelDescription.xml"))
    with pytest.raises(CosimError, match="^A: fmi2Instantiate failed before the time loop "
                                         r"\(status error\): .*Cannot find shared library"):
        simulate(System().add("B", strict_fmus["Strict3"]).add("A", empty))


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("stop_at", [0.5, 0.45])
def test_termination_request_ends_the_run_normally(strict_fmus, model, stop_at, no_leaks):
    """Stop at 0.45 s falls inside the step 0.4 -> 0.5: the FMU's last
    successful time is 0.5 s, the last recorded point."""
    from vbi_cosim.master import System, simulate
    system = System().add("A", strict_fmus[model], u=1.0, stop_at=stop_at)
    r = simulate(system, step=0.1, stop_time=1.0)
    assert r.success and r.status == 1
    api = "fmi2" if model == "Strict2" else "fmi3"
    assert r.message.startswith(f"A requested termination at t = 0.5 s ({api}DoStep returned ")
    assert r.info["terminated_by"] == {"component": "A", "function": f"{api}DoStep", "time": 0.5}
    assert np.allclose(r.t, 0.1 * np.arange(6), rtol=0, atol=1e-15) and r.t[-1] == 0.5
    assert np.allclose(r["A.x"], 0.1 * np.arange(6), rtol=0, atol=1e-15)   # the last point too
    assert np.array_equal(r["A.steps"], np.arange(6))
    assert "cleanup_errors" not in r.info       # fmi2Terminate was legal there


def test_termination_request_in_a_mixed_system(strict_fmus, no_leaks):
    from vbi_cosim.master import System, simulate
    system = (System().add("A", strict_fmus["Strict2"], u=1.0)
              .add("B", strict_fmus["Strict3"], stop_at=0.3).connect("A.y", "B.u"))
    r = simulate(system, step=0.1, stop_time=1.0, coupling="gauss-seidel")
    assert r.success and r.status == 1 and r.t[-1] == pytest.approx(0.3)
    assert "B requested termination at t = 0.3 s" in r.message
    assert np.allclose(r["B.x"], [0.0, 0.1, 0.2, 0.3], rtol=0, atol=1e-15)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("parameters,text", [
    ({"kk": 1.0}, "model 'Strict.' has no variable 'kk'"),
    ({"k": 20.0}, "k = 20.0 is above its maximum 10"),
    ({"k": -1}, "k = -1.0 is below its minimum 0"),
    ({"level": 0}, "level = 0 is below its minimum 1"),
    ({"level": 1.5}, "level = 1.5 is not a valid "),
    ({"k": "abc"}, "k = 'abc' is not a valid "),
    ({"c": 1.0}, "c cannot be set: it is a constant"),
    ({"y": 1.0}, "y cannot be set: it is a calculated output"),
    ({"b_in": "maybe"}, "b_in = 'maybe' is not a valid Boolean"),
    ({"s_in": 3}, "s_in = 3 is not a valid String"),
])
def test_bad_parameter_refused_before_any_fmu_call(strict_fmus, model, parameters, text,
                                                   count_calls, no_leaks):
    from vbi_cosim.master import Execution, System
    system = System().add("A", strict_fmus[model], **parameters)
    with pytest.raises(ValueError, match=f"^component 'A': {text}"):
        Execution(system).run()
    assert count_calls["instantiate"] == 0


@pytest.mark.parametrize("source,target,text", [
    ("A.y", "B.n_in", "A.y is (Real|Float64) but B.n_in is (Integer|Int32); only equal types"),
    ("A.s_out", "B.u", "A.s_out is String but B.u is (Real|Float64)"),
    ("A.y", "B.y", "the target B.y is not an input \\(output\\)"),
    ("A.u", "B.u", "the source A.u is not an output \\(input\\)"),
    ("A.nothing", "B.u", "has no variable 'nothing'"),
])
def test_bad_connection_refused_naming_both_ends(strict_fmus, source, target, text, count_calls,
                                                 no_leaks):
    from vbi_cosim.master import Execution, System
    system = (System().add("A", strict_fmus["Strict2"]).add("B", strict_fmus["Strict3"])
              .connect(source, target))
    with pytest.raises(ValueError, match=f"^connection {source} -> {target}: .*{text}"):
        Execution(system, step=0.1, stop_time=1.0).run()
    assert count_calls["instantiate"] == 0


@pytest.mark.parametrize("model", MODELS)
def test_error_in_initialisation_is_the_one_reported(strict_fmus, model, no_leaks):
    """k * level = 30 > 20: the FMU refuses fmiXExitInitializationMode. The
    master must then not call fmiXTerminate (the strict FMU would answer
    'Illegal call sequence'), and the FMU's own error is raised."""
    from vbi_cosim.master import CosimError, System, simulate
    api = "fmi2" if model == "Strict2" else "fmi3"
    system = (System().add("B", strict_fmus["Strict2"])
              .add("A", strict_fmus[model], k=10.0, level=3))
    with pytest.raises(CosimError) as info:
        simulate(system)
    err = info.value
    assert (err.component, err.function, err.status) == ("A", f"{api}ExitInitializationMode",
                                                          "error")
    assert str(err).splitlines()[0] == (f"A: {api}ExitInitializationMode failed at t = 0 s "
                                        "(status error): returned error: k * level must be <= 20.")
    assert any("k * level must be <= 20" in line for line in err.log)
    assert not any("Illegal call sequence" in line for line in err.log)
    assert not getattr(err, "__notes__", None)             # no failure while cleaning up


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("coupling", ["jacobi", "iterative"])
def test_error_in_the_loop_returns_failed_result(strict_fmus, model, coupling, no_leaks):
    """A refuses its first step (u < 0): the Result up to t0, A's own error,
    and no illegal fmiXTerminate on A while cleaning up (the strict FMU would
    refuse it, which would show in cleanup_errors)."""
    from vbi_cosim.master import System, simulate
    api = "fmi2" if model == "Strict2" else "fmi3"
    system = System().add("B", strict_fmus["Strict2"], u=1.0).add("A", strict_fmus[model], u=-1.0)
    r = simulate(system, step=0.1, stop_time=1.0, coupling=coupling)
    assert not r.success and r.status == -1
    err = r.info["error"]
    assert (err["component"], err["function"], err["time"]) == ("A", f"{api}DoStep", 0.0)
    assert any("u must be >= 0" in line for line in err["log"])
    assert r.t.tolist() == [0.0]
    assert "cleanup_errors" not in r.info


def test_missing_default_experiment_names_what_is_missing(strict_fmus, tmp_path):
    from vbi_cosim.master import Execution, System
    fmu = strict_build.build("Strict2", tmp_path, "NoStep",
                             edit=lambda x: x.replace(' stepSize="0.1"', ""))
    with pytest.raises(ValueError, match=r"^no step: give step \(neither the system nor any "
                                         r"FMU declares a DefaultExperiment stepSize\)"):
        Execution(System().add("A", fmu))
    none = strict_build.build("Strict3", tmp_path, "NoExperiment",
                              edit=lambda x: x.replace(
                                  '<DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>',
                                  ""))
    with pytest.raises(ValueError, match="^no stop time and no step: give stop_time and step"):
        Execution(System().add("A", none))
    assert Execution(System().add("A", fmu), step=0.25).stop_time == 1.0


def test_explicit_values_win_over_the_default_experiment(strict_fmus):
    from vbi_cosim.master import Execution, System
    ex = Execution(System().add("A", strict_fmus["Strict3"]), step=0.05, stop_time=0.2)
    assert (ex.h, ex.stop_time, ex.n_steps) == (0.05, 0.2, 4)
    assert ex.experiment_source["stepSize"] == "given"


def test_given_values_win_over_default_experiments_that_differ(strict_fmus, tmp_path):
    """Two FMUs whose DefaultExperiments differ in step and stop time: the
    caller's values are taken (the defaults are not compared); a key not given
    is still taken from the FMUs, and refused while they differ."""
    from vbi_cosim.master import Execution, System
    other = strict_build.build("Strict2", tmp_path, "OtherDefaults", edit=lambda x: x.replace(
        'stopTime="1" stepSize="0.1"', 'stopTime="2" stepSize="0.01"'))
    system = System().add("A", strict_fmus["Strict2"]).add("B", other)
    ex = Execution(system, step=0.001, stop_time=0.5, start_time=0.0)
    assert (ex.h, ex.stop_time, ex.start_time, ex.n_steps) == (0.001, 0.5, 0.0, 500)
    assert set(ex.experiment_source.values()) == {"given"}
    r = Execution(system, step=0.05, stop_time=0.2).run()
    assert r.success and np.array_equal(r.t, 0.05 * np.arange(5))      # t = t0 + n h
    with pytest.raises(ValueError, match=r"^the FMUs' DefaultExperiment stopTime differ "
                                         r"\(A: 1, B: 2\); give the stop time"):
        Execution(system, step=0.05)
    with pytest.raises(ValueError, match=r"^the FMUs' DefaultExperiment stepSize differ "
                                         r"\(A: 0.1, B: 0.01\); give the step"):
        Execution(system, stop_time=1.0)


@pytest.mark.parametrize("edit,text", [
    (lambda x: x.replace("<CoSimulation", "<ModelExchange"),
     "Strict3 is not a co-simulation FMU \\(model exchange\\); the master runs co-simulation"),
    (lambda x: x.replace("</ModelVariables>", '<Clock name="tick" valueReference="19" '
                         'causality="input" variability="discrete"/></ModelVariables>'),
     "Strict3 declares clocks \\(tick\\); clocks, event mode and scheduled execution are not"),
])
def test_unsupported_fmi3_features_refused_in_one_line(strict_fmus, tmp_path, edit, text):
    import warnings

    from vbi_cosim.master import Execution, System
    fmu = strict_build.build("Strict3", tmp_path, "Refused", edit=edit)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)    # fmpy's validation of the edit
        with pytest.raises(ValueError, match=f"^{text}") as info:
            Execution(System().add("A", fmu), step=0.1, stop_time=1.0)
    assert "\n" not in str(info.value)


def test_state_rollback_and_serialisation_fmi3(strict_fmus, no_leaks):
    from vbi_cosim.master.fmu_slaves import fmu_slave
    with fmu_slave(strict_fmus["Strict3"], "A") as s:
        u, x = s.info.variable("u").vr, s.info.variable("x").vr
        s.setup(0.0, 1.0)
        s.enter_initialization()
        s.exit_initialization()
        s.set_real([u], [1.0])
        s.do_step(0.0, 0.1)
        state = s.get_state()
        blob = s.serialize_state(state)
        s.do_step(0.1, 0.1)
        assert s.get_real([x])[0] == pytest.approx(0.2)
        s.set_state(s.deserialize_state(blob))
        assert s.get_real([x])[0] == pytest.approx(0.1)
        s.set_state(state)
        s.do_step(0.1, 0.1)
        assert s.get_real([x])[0] == pytest.approx(0.2)
        s.free_state(state)
        vr = s.info.variable("blob_in").vr
        s.set_values("Binary", [vr], [b"\x01\x02\x03"])
        assert s.get_values("Binary", [s.info.variable("blob_out").vr]) == [b"\x03\x02\x01"]


def test_csv_of_every_type(strict_fmus, tmp_path):
    from vbi_cosim.master import Execution, System
    ex = Execution(System().add("A", strict_fmus["Strict3"], s_in="a,b", b_in=True),
                   stop_time=0.2)
    assert ex.run().success
    text = ex.recorder.to_csv(tmp_path / "out.csv").read_text().splitlines()
    assert text[0].startswith("t [s],A.y [],A.x []")
    # y = k u = 0, x = 0, n_out = 2 * 0 + 1, b_out = not True, steps, big, f32, s_out, blob_out
    assert text[-1] == '0.2,0.0,0.0,1,false,2,20000000000,0.0,"a,b!",'


def test_run_ssp_bad_parameter_exits_2_naming_the_component(strict_fmus, tmp_path):
    from ssp_writer import run_ssp, write_ssp
    for k, code in ((20.0, 2), (2.0, 0)):
        ssp = write_ssp(tmp_path / f"s{k}.ssp", {"B": (strict_fmus["Strict2"], {}),
                                                 "A": (strict_fmus["Strict3"], {"k": k})},
                        [("A.y", "B.u")])
        done = run_ssp(ssp, tmp_path / f"out{k}")
        assert done.returncode == code, done.stderr
        if code == 2:
            assert done.stderr.strip() == ("vbi-cosim run-ssp: error: component 'A': "
                                           "k = 20.0 is above its maximum 10")
            assert not (tmp_path / f"out{k}").exists()      # nothing half-written
        else:   # step and stop time from the FMUs' DefaultExperiment (both 0.1 s, 1 s)
            assert "10 steps of 0.1 s" in done.stdout


def test_run_ssp_unwritable_out_exits_2_naming_it_before_running(strict_fmus, tmp_path):
    """An --out that cannot be made (under /proc, or below a file): one line
    naming --out, exit 2, before any FMU runs."""
    from ssp_writer import run_ssp, write_ssp
    ssp = write_ssp(tmp_path / "s.ssp", {"A": (strict_fmus["Strict2"], {})})
    (tmp_path / "afile").write_text("")
    for out, why in (("/proc/x", "No such file or directory"),
                     (tmp_path / "afile" / "x", "Not a directory")):
        done = run_ssp(ssp, out)
        assert done.returncode == 2, done.stderr
        assert done.stderr.strip() == (f"vbi-cosim run-ssp: error: --out {str(out)!r}: "
                                       f"cannot create or write this folder ({why})")
        assert done.stdout == ""


def test_gauss_seidel_orders_by_string_connections_too(strict_fmus, no_leaks):
    """B (listed first) feeds its s_in straight through to s_out: it must step
    after A, whose s_out it reads."""
    from vbi_cosim.master import System, simulate
    system = (System().add("B", strict_fmus["Strict3"]).add("A", strict_fmus["Strict2"], s_in="x")
              .connect("A.s_out", "B.s_in"))
    r = simulate(system, stop_time=0.2, coupling="gauss-seidel")
    assert r.success and r.info["order"] == ["A", "B"]
    assert list(r["B.s_out"]) == ["x!!"] * 3


@pytest.mark.parametrize("coupling,lag", [("jacobi", 1), ("gauss-seidel", 0), ("iterative", 0)])
def test_changing_integer_connection(strict_fmus, coupling, lag, no_leaks):
    """A.steps (n after n steps) feeds B.n_in; B.n_out = 2 n_in + 1. Jacobi
    gives B the value of the step's start (n - 1), Gauss-Seidel and the
    iterated coupling the fresh one (n); the iteration takes the integer as
    it comes (no relaxation to a fraction), even with omega0 = 0.5."""
    from vbi_cosim.master import System, simulate
    system = (System().add("A", strict_fmus["Strict2"]).add("B", strict_fmus["Strict2"])
              .connect("A.steps", "B.n_in"))
    options = dict(omega0=0.5) if coupling == "iterative" else {}
    r = simulate(system, stop_time=0.5, coupling=coupling, **options)
    assert r.success, r.message
    n = np.arange(6)
    assert np.array_equal(r["B.n_out"], 2 * np.maximum(n - lag, 0) + 1)
    if coupling == "iterative":
        assert r.info["iterations"]["max"] <= 2
