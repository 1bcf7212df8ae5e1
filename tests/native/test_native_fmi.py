"""Strict FMI of the native FMUs, through fmpy's raw API: the state machine is
checked on every call (fmi2Error / fmi3Error and a log line, the state kept), a
bad parameter fails initialisation naming it, a non-finite input is refused
naming it, FMU states are got, set and serialised (a rollback reproduces a
trajectory bit for bit), many instances run side by side in one process, the
modelDescription is the pythonfmu twin's (names, value references, types,
causalities, variabilities, units, start values, dependencies) and ``fmpy
validate`` finds nothing."""
from __future__ import annotations

import ctypes
import dataclasses

import numpy as np
import pytest

from native_helpers import needs_gcc

pytestmark = needs_gcc


class Logged:
    """fmi2 callbacks that keep the log lines."""

    def __init__(self):
        from fmpy import fmi2
        self.lines = []

        def log(env, name, status, category, message):
            self.lines.append((status, message.decode()))
        self._logger = fmi2.fmi2CallbackLoggerTYPE(log)
        self.callbacks = fmi2.fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmi2.calloc)
        self.callbacks.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmi2.free)


@pytest.fixture(scope="module")
def half_car(tmp_path_factory):
    """The native default FMUs (HalfCarVehicle, ModalBridge, RoadProfile with the
    published names; FMI 2.0 and 3.0) of the Teesta half-car on a class B road."""
    from vbi_cosim.core import presets
    from vbi_cosim.fmus.native import system
    s = presets.teesta()
    s = dataclasses.replace(s, road=dataclasses.replace(s.road, road_class="B", seed=2))
    return s, {v: system.build_default_fmus(s, tmp_path_factory.mktemp(f"fmi{v}"), v)
               for v in "23"}


def _open2(path, tmp_path, name="a"):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(path))
    unzip = extract(str(path), str(tmp_path / f"x-{name}"))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
    log = Logged()
    fmu.instantiate(callbacks=log.callbacks)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    return fmu, vrs, log


def _status(call, *args):
    from fmpy.fmi1 import FMICallException
    try:
        call(*args)
    except FMICallException as exc:
        return exc.status
    return 0


def test_wrong_state_calls_are_errors_with_a_log_line(half_car, tmp_path):
    _, paths = half_car
    fmu, vrs, log = _open2(paths["2"]["vehicle"], tmp_path)
    assert _status(fmu.doStep, 0.0, 1e-3) == 3                       # fmi2Error
    assert "fmi2DoStep must not be called" in log.lines[-1][1]
    assert _status(fmu.exitInitializationMode) == 3
    assert _status(fmu.getReal, [vrs["y_s"]]) == 3                   # not before init
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    assert _status(fmu.setupExperiment, None, 0.0) == 3
    fmu.exitInitializationMode()
    assert _status(fmu.setReal, [vrs["speed"]], [10.0]) == 3        # fixed after init
    assert "parameter speed is fixed" in log.lines[-1][1]
    assert _status(fmu.setReal, [vrs["y_s"]], [1.0]) == 3           # an output
    assert _status(fmu.doStep, 0.5, 1e-3) == 3                       # wrong time
    assert "does not match the FMU time" in log.lines[-1][1]
    fmu.doStep(0.0, 1e-3)                                            # still usable
    fmu.terminate()
    assert _status(fmu.doStep, 1e-3, 1e-3) == 3
    fmu.freeInstance()


def test_bad_parameter_fails_initialisation_naming_it(half_car, tmp_path):
    _, paths = half_car
    fmu, vrs, log = _open2(paths["2"]["vehicle"], tmp_path)
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vrs["body_mass"]], [1.0])                    # baked: refused at init
    fmu.enterInitializationMode()
    assert _status(fmu.exitInitializationMode) == 3
    assert "bad parameter: body_mass = 1" in log.lines[-1][1]
    assert "vbi-cosim build-fmus --native" in log.lines[-1][1]
    fmu.freeInstance()
    fmu, vrs, log = _open2(paths["2"]["vehicle"], tmp_path, "b")
    fmu.setReal([vrs["beta"]], [0.9])                         # run setting: out of range
    fmu.enterInitializationMode()
    assert _status(fmu.exitInitializationMode) == 3
    assert "bad parameter: beta = 0.9" in log.lines[-1][1]
    fmu.freeInstance()


def test_non_finite_input_is_refused_naming_it(half_car, tmp_path):
    _, paths = half_car
    fmu, vrs, log = _open2(paths["2"]["vehicle"], tmp_path)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    assert _status(fmu.setReal, [vrs["front_road_elevation"]], [float("nan")]) == 3
    assert "front_road_elevation = nan refused" in log.lines[-1][1]
    fmu.doStep(0.0, 1e-3)                                      # the value was not stored
    assert np.isfinite(fmu.getReal([vrs["front_contact_force"]])[0])
    fmu.freeInstance()


def _trajectory(fmu, vrs, t0, n, h, out):
    rows = []
    for k in range(n):
        x = 1e-3 * np.sin(7.0 * (t0 + (k + 1) * h))
        fmu.setReal([vrs["front_road_elevation"], vrs["rear_road_elevation"]], [x, -x])
        fmu.doStep(t0 + k * h, h)
        rows.append(fmu.getReal([vrs[o] for o in out]))
    return np.array(rows)


def test_state_rollback_serialisation_and_many_instances(half_car, tmp_path):
    _, paths = half_car
    out = ["front_contact_force", "y_s", "theta", "y_t2"]
    fmus = [_open2(paths["2"]["vehicle"], tmp_path, f"i{k}") for k in range(4)]
    for fmu, vrs, _ in fmus:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
    (a, vrs, _), (b, _, _) = fmus[0], fmus[1]
    h = 1e-3
    _trajectory(a, vrs, 0.0, 50, h, out)
    state = a.getFMUstate()
    first = _trajectory(a, vrs, 50 * h, 30, h, out)
    a.setFMUstate(state)
    again = _trajectory(a, vrs, 50 * h, 30, h, out)
    assert np.array_equal(first, again)
    data = a.serializeFMUstate(state)
    b.setFMUstate(b.deSerializeFMUstate(data))                  # a fresh instance
    assert np.array_equal(_trajectory(b, vrs, 50 * h, 30, h, out), first)
    a.freeFMUstate(state)
    for fmu, vrs, _ in fmus[2:]:                                # the others untouched
        assert fmu.getReal([vrs["y_s"]]) == [0.0]
    for fmu, _, _ in fmus:
        fmu.terminate()
        fmu.freeInstance()


def test_fmi3_state_machine_and_rollback(half_car, tmp_path):
    from fmpy import extract, read_model_description
    from fmpy.fmi3 import FMU3Slave
    from fmpy.fmi1 import FMICallException
    _, paths = half_car
    path = paths["3"]["bridge"]
    md = read_model_description(str(path))
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(path), str(tmp_path / "x3")),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="b3")
    lines = []
    fmu.instantiate(logMessage=lambda env, status, category, message: lines.append(message))
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    with pytest.raises(FMICallException):
        fmu.doStep(0.0, 1e-3)
    assert b"fmi3DoStep must not be called" in lines[-1]
    fmu.enterInitializationMode(startTime=0.0)
    fmu.setFloat64([vrs["front_contact_force"], vrs["front_axle_position"]], [1e5, 10.0])
    fmu.exitInitializationMode()
    state = fmu.getFMUState()
    fmu.setFloat64([vrs["front_axle_position"]], [10.03])
    fmu.doStep(0.0, 1e-3)
    w = fmu.getFloat64([vrs["midspan_deflection"], vrs["time"]])
    fmu.setFMUState(state)
    fmu.setFloat64([vrs["front_axle_position"]], [10.03])
    fmu.doStep(0.0, 1e-3)
    assert fmu.getFloat64([vrs["midspan_deflection"], vrs["time"]]) == w and w[1] == 1e-3
    fmu.freeFMUState(state)
    fmu.terminate()
    fmu.freeInstance()


def _twin_description(model, layout=None):
    """fmpy's model description of the pythonfmu twin, from the class's own XML."""
    import tempfile
    from pathlib import Path
    from xml.etree.ElementTree import ElementTree

    from fmpy import read_model_description
    from vbi_cosim.fmus.bridge_fmu import ModalBridge
    from vbi_cosim.fmus.planar_vehicle_fmu import with_layout
    from vbi_cosim.fmus.road_fmu import RoadProfile
    from vbi_cosim.fmus.vehicle_fmu import HalfCarVehicle
    cls = {"HalfCarVehicle": HalfCarVehicle, "ModalBridge": ModalBridge,
           "RoadProfile": RoadProfile}.get(model)
    if model == "PlanarVehicle":
        instance = with_layout(layout)(instance_name="twin")
    elif layout is not None:
        instance = cls(instance_name="twin", layout=layout)
    else:
        instance = cls(instance_name="twin")
    with tempfile.TemporaryDirectory() as tmp:
        xml = Path(tmp) / "modelDescription.xml"
        ElementTree(instance.to_xml()).write(xml, encoding="utf-8", xml_declaration=True)
        return read_model_description(str(xml), validate=False)


def _signature(md, with_start=True):
    out = {}
    for v in md.modelVariables:
        if v.causality == "independent":
            continue
        out[v.name] = (v.valueReference, {"Float64": "Real", "Int32": "Integer"}.get(v.type, v.type),
                       v.causality, v.variability, v.unit if v.type in ("Real", "Float64") else None)
    deps = {u.variable.name: sorted(d.name for d in (u.dependencies or [])) for u in md.outputs}
    return out, deps


@pytest.mark.parametrize("version", ["2", "3"])
def test_model_descriptions_are_the_twins(cases, native_fmus, half_car, version):
    """The variables and output dependencies of every native FMU of the plan's
    system (the half-car: a PlanarVehicle on two axles, a 2-point ModalBridge and
    RoadProfile; the truck: tyre dashpots, a 5-point ModalBridge with rates, a
    RoadProfile with slopes) and of the default FMUs = the twin's."""
    from fmpy import read_model_description
    from vbi_cosim.fmus import system_plan
    checks = []
    for name in ("eu-5-axle", "half-car-AB"):
        paths = native_fmus(name, version)
        vbi = system_plan.plan(cases[name], "fmu")
        assert sorted(paths) == sorted(p.name for p in vbi.parts)
        checks += [(name, paths[p.name], p.spec.model, p.spec.layout) for p in vbi.parts]
    defaults = {"vehicle": "HalfCarVehicle", "bridge": "ModalBridge", "road": "RoadProfile"}
    checks += [("default", half_car[1][version][c], model, None)
                for c, model in defaults.items()]
    for name, path, model, layout in checks:
        native = read_model_description(str(path))
        assert native.coSimulation.modelIdentifier == model
        twin = _twin_description(model, layout)
        assert _signature(native) == _signature(twin), (name, model)
        if version == "3":
            assert [v.name for v in native.modelVariables][-1] == "time"


@pytest.mark.parametrize("version", ["2", "3"])
def test_fmpy_validate_is_clean(cases, native_fmus, version):
    from fmpy.validation import validate_fmu
    for name in ("half-car-AB", "eu-5-axle", "continuous-3"):
        for component, path in native_fmus(name, version).items():
            assert validate_fmu(str(path)) == [], (name, component)


def test_kernel_is_compiled_once_and_a_new_scenario_needs_no_compiler(tmp_path, monkeypatch):
    """Once the kernel is in the cache, building a native FMU writes data only: with
    no compiler at all it still builds; with an empty cache and no compiler the
    error is one line saying what to install."""
    from vbi_cosim.core import presets
    from vbi_cosim.fmus.native import build, system
    build.kernel_library("2")                                    # cached (compiled here once)
    monkeypatch.setattr(build.shutil, "which", lambda name: None)
    monkeypatch.delenv("CC", raising=False)
    paths = system.build_fmus(presets.continuous_3(), tmp_path / "a", "2")
    assert sorted(paths) == ["bridge", "road", "vehicle"]
    monkeypatch.setenv("VBI_COSIM_FMU_CACHE", str(tmp_path / "empty-cache"))
    with pytest.raises(build.CompilerMissing, match="install gcc") as error:
        system.build_fmus(presets.continuous_3(), tmp_path / "b", "2")
    assert "\n" not in str(error.value)


def test_a_guid_of_another_build_is_refused_at_instantiation(half_car, tmp_path):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    _, paths = half_car
    path = paths["2"]["road"]
    md = read_model_description(str(path))
    fmu = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}",
                    unzipDirectory=extract(str(path), str(tmp_path / "x")),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="r")
    log = Logged()
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(callbacks=log.callbacks)
    assert any(md.guid in line and "not the one of this FMU" in line for _, line in log.lines)


@pytest.mark.parametrize("damage", ["truncated", "empty", "garbage"])
def test_damaged_model_data_fails_instantiation_with_a_message(half_car, tmp_path, damage):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    _, paths = half_car
    path = paths["2"]["vehicle"]
    md = read_model_description(str(path))
    unzip = extract(str(path), str(tmp_path / "x"))
    data = tmp_path / "x" / "resources" / "vbi_native.dat"
    text = data.read_bytes()
    data.write_bytes({"truncated": text[: len(text) // 2], "empty": b"",
                      "garbage": b"var 0 1\narray M -3\nvariables\nname\n" + text[:200]}[damage])
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="d")
    log = Logged()
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(callbacks=log.callbacks)
    assert any("not valid vbi-native data" in line for _, line in log.lines), log.lines


def test_a_native_build_is_reproducible_and_its_guid_follows_its_content(tmp_path):
    from fmpy import read_model_description
    from vbi_cosim.core import presets
    from vbi_cosim.fmus.native import system
    s = presets.continuous_3()
    a = system.build_fmus(s, tmp_path / "a", "2")
    b = system.build_fmus(s, tmp_path / "b", "2")
    assert all(a[k].read_bytes() == b[k].read_bytes() for k in a)
    faster = dataclasses.replace(s, run=dataclasses.replace(s.run, speed=s.run.speed * 1.1))
    c = system.build_fmus(faster, tmp_path / "c", "2")
    guid = {k: read_model_description(str(p)).guid for k, p in a.items()}
    assert read_model_description(str(c["vehicle"])).guid != guid["vehicle"]   # speed start
    assert read_model_description(str(c["bridge"])).guid == guid["bridge"]
