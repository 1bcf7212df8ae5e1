"""The exported SSP: a scenario that survives any importer, reproducible archives.

Truth: the scenario itself (its parameter values, the crossing time of
``approach + span + wheelbase`` at the run's speed) and, for what a host that
ignores the SSD sees, the FMUs run by fmpy with no parameter set at all.
"""
import dataclasses
import hashlib
import math
import subprocess
import zipfile
from xml.etree import ElementTree

import numpy as np
import pytest

from vbi_cosim.fmus import interface
from vbi_cosim.fmus.build import ensure_fmus
from vbi_cosim.fmus.ssp_export import stop_time_on_grid, write_ssp
from vbi_cosim.core import presets
from vbi_cosim.core.road import road_profile
from entry_point import VBI_COSIM

SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
SSC = "{http://ssp-standard.org/SSP1/SystemStructureCommon}"
EXE = VBI_COSIM


def rough_scenario():
    """Not the preset: another road, seed, speed and span."""
    sc = presets.teesta()
    return dataclasses.replace(
        sc, road=dataclasses.replace(sc.road, road_class="C-D", seed=7),
        run=dataclasses.replace(sc.run, speed=60 / 3.6),
        bridge=dataclasses.replace(sc.bridge, span=40.0))


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("fmu-cache")


@pytest.fixture(scope="module")
def exported(cache, tmp_path_factory, monkeypatch_module):
    monkeypatch_module.setenv("VBI_COSIM_FMU_CACHE", str(cache))
    out = tmp_path_factory.mktemp("export")
    return write_ssp(out / "rough.ssp", rough_scenario())


@pytest.fixture(scope="module")
def monkeypatch_module():
    mp = pytest.MonkeyPatch()
    yield mp
    mp.undo()


def _unpack(ssp, folder):
    with zipfile.ZipFile(ssp) as z:
        z.extractall(folder)
    return folder


def test_stop_time_is_a_whole_number_of_steps():
    assert stop_time_on_grid(4.7385, 1e-3) == pytest.approx(4.739, abs=1e-15)
    assert stop_time_on_grid(4.739, 1e-3) == 4739 * 1e-3
    assert stop_time_on_grid(0.3, 0.1) == 3 * 0.1       # 0.3 / 0.1 = 2.9999999999999996


def _system(ssp):
    with zipfile.ZipFile(ssp) as z:
        root = ElementTree.fromstring(z.read("SystemStructure.ssd"))
    return root, root.find(f"{SSD}System")


def test_the_ssd_stop_time_and_no_system_outputs_by_default(exported):
    sc = rough_scenario()
    root, system = _system(exported)
    stop = float(root.find(f"{SSD}DefaultExperiment").get("stopTime"))
    crossing = (sc.road.approach + sc.bridge.span + sc.vehicle.wheelbase) / sc.run.speed
    n = stop / sc.run.time_step
    assert abs(n - round(n)) < 1e-9 and crossing <= stop < crossing + sc.run.time_step
    assert system.find(f"{SSD}Connectors") is None       # libcosim and ecos refuse them
    assert all(c.get("endElement") for c in system.find(f"{SSD}Connections"))


def test_system_outputs_on_request_carry_the_result_wheel_names(tmp_path, cache,
                                                                monkeypatch):
    monkeypatch.setenv("VBI_COSIM_FMU_CACHE", str(cache))
    _, system = _system(write_ssp(tmp_path / "out.ssp", rough_scenario(),
                                  system_outputs=True))
    outputs = {c.get("name"): c.get("kind") for c in system.find(f"{SSD}Connectors")}
    assert outputs == {"midspan_deflection": "output", "front_contact_force": "output",
                       "rear_contact_force": "output"}
    to_system = {(c.get("startElement"), c.get("startConnector"), c.get("endConnector"))
                 for c in system.find(f"{SSD}Connections") if c.get("endElement") is None}
    assert to_system == {("bridge", "midspan_deflection", "midspan_deflection"),
                         ("vehicle", "axle1_contact_force", "front_contact_force"),
                         ("vehicle", "axle2_contact_force", "rear_contact_force")}


def test_the_packed_fmus_carry_the_scenario_as_start_values(exported, tmp_path):
    from fmpy import read_model_description
    from vbi_cosim.fmus import system_plan
    folder = _unpack(exported, tmp_path)
    sc = rough_scenario()
    parts = system_plan.plan(sc, roughness_from="fmu").parts
    assert [p.name for p in parts] == ["vehicle", "bridge", "road"]
    for part in parts:
        md = read_model_description(str(folder / "resources" /
                                        f"{part.spec.model}_{part.name}.fmu"))
        starts = {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}
        for name, value in part.parameters.items():
            text = starts[name]
            if isinstance(value, bool):
                assert text == ("true" if value else "false"), name
            elif isinstance(value, (int, float)):
                assert float(text) == pytest.approx(float(value), rel=1e-15), name
            else:
                assert text == str(value), name


def test_a_host_that_ignores_the_ssd_still_runs_the_scenario(exported, tmp_path):
    """fmpy runs each packed FMU with no parameter set: the road FMU gives the
    scenario's profile, the vehicle moves at the scenario's speed from its start,
    the bridge is the scenario's (its packed definition)."""
    import json
    from fmpy import simulate_fmu
    folder = _unpack(exported, tmp_path)
    sc = rough_scenario()
    vehicle = simulate_fmu(str(folder / "resources" / "PlanarVehicle_vehicle.fmu"),
                           stop_time=0.1, step_size=1e-3, output=["axle1_position"])
    assert vehicle["axle1_position"][-1] == pytest.approx(
        -sc.road.approach + sc.run.speed * 0.1, rel=1e-12)
    road = simulate_fmu(str(folder / "resources" / "RoadProfile_road.fmu"), stop_time=0.002,
                        step_size=1e-3, output=["p1_elevation"],
                        start_values={"p1_position": 12.34})
    truth = road_profile(sc.road).elevation(np.array([12.34]))[0]
    assert truth != 0.0
    assert road["p1_elevation"][-1] == truth
    with zipfile.ZipFile(folder / "resources" / "ModalBridge_bridge.fmu") as z:
        bridge = json.loads(z.read(f"resources/{interface.BRIDGE_RESOURCE}"))
    assert bridge["span"] == 40.0


def test_same_inputs_same_archives_and_reproducible_default_fmus(cache, tmp_path,
                                                                 monkeypatch):
    monkeypatch.setenv("VBI_COSIM_FMU_CACHE", str(cache))
    a = write_ssp(tmp_path / "a.ssp", presets.teesta())
    b = write_ssp(tmp_path / "b.ssp", presets.teesta())
    assert a.read_bytes() == b.read_bytes()
    defaults = ensure_fmus()                       # what build-fmus gives
    guids = {m: _guid(p) for m, p in defaults.items()}
    assert len(set(guids.values())) == 3
    digest = hashlib.sha256(defaults[interface.VEHICLE].read_bytes()).hexdigest()
    rebuilt = ensure_fmus(tmp_path / "again")      # another folder, same inputs
    assert hashlib.sha256(rebuilt[interface.VEHICLE].read_bytes()).hexdigest() == digest


def _guid(fmu):
    from fmpy import read_model_description
    return read_model_description(str(fmu)).guid


@pytest.mark.skipif(EXE is None, reason="vbi-cosim not installed")
def test_run_ssp_runs_our_own_export_with_its_defaults(exported, tmp_path):
    done = subprocess.run([EXE, "run-ssp", str(exported), "--out", str(tmp_path / "o")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    sc = rough_scenario()
    steps = math.ceil((sc.road.approach + sc.bridge.span + sc.vehicle.wheelbase)
                      / sc.run.speed / sc.run.time_step - 1e-9)
    assert f"{steps} steps of 0.001 s" in done.stdout
