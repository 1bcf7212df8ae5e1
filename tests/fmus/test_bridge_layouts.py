"""The ModalBridge FMU built for any bridge (``specs.bridge_spec``): a continuous
girder and a bridge of imported modes, alone in fmpy under moving constant forces.

Truth: the monolithic solver of the same bridge (``monolithic.simulate_moving_loads``,
an independent Newmark loop over the uncoupled modal equations) for the deck
deflections, and ``load_effects`` applied to its modal history for the effects
at the named points; both must agree with the FMU to round-off. The moving-load
response itself is checked against closed forms in tests/physics.
"""
import dataclasses
import json
import zipfile
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from vbi_cosim.core import load_effects, modal, modes_file, presets
from vbi_cosim.core.crossing import crossing
from vbi_cosim.fmus import build, interface, layouts, specs
from vbi_cosim.core.monolithic import simulate_moving_loads
from vbi_cosim.core.params import Girder, Run

from vbi_fmu_testhost import Host

DT = 4e-3


def _scenario(bridge):
    """The half-car at 100 km/h from 2 m before the deck, dt = 4 ms."""
    sc = presets.teesta()
    road = dataclasses.replace(sc.road, approach=2.0)
    return dataclasses.replace(sc, bridge=bridge, road=road,
                               run=Run(speed=100 / 3.6, time_step=DT, vbi=False))


def _drive(path, cross, outputs):
    """The FMU under the crossing's constant axle forces at its axle positions:
    the outputs after each step, (n_t, len(outputs)), row 0 at t0."""
    host = Host(path)
    x = cross.positions
    w = cross.vehicle.static_loads
    names = [(f"p{k}_position", f"p{k}_contact_force") for k in range(1, x.shape[1] + 1)]

    def inputs(n):
        return {**{p: x[n, k] for k, (p, _) in enumerate(names)},
                **{f: w[k] for k, (_, f) in enumerate(names)}}

    s = host.new("bridge", inputs=inputs(0))
    s.exitInitializationMode()
    rows = [host.get(s, outputs)]
    for n in range(x.shape[0] - 1):
        host.set(s, inputs(n + 1))
        s.doStep(currentCommunicationPoint=n * DT, communicationStepSize=DT)
        rows.append(host.get(s, outputs))
    s.terminate()
    s.freeInstance()
    return np.array(rows)


def _effect_names(effects):
    return [layouts.effect_output(p, e) for p, e in effects.keys]


def _check_against_monolithic(path, bridge, corrected):
    cross = crossing(_scenario(bridge))
    mono = simulate_moving_loads(cross)
    effects = load_effects.load_effects(bridge, cross.basis)
    assert effects.keys
    truth = load_effects.effect_arrays(effects, mono, corrected=corrected)
    names = ["p1_deflection", "p2_deflection", "midspan_deflection"] + _effect_names(effects)
    got = _drive(path, cross, names)
    expected = np.column_stack([mono["front_displacement"], mono["rear_displacement"],
                                mono["midspan_displacement"]]
                               + [truth[n] for n in _effect_names(effects)])
    scale = np.abs(expected).max(axis=0)
    assert np.all(scale > 0)
    err = np.abs(got - expected).max(axis=0) / scale
    assert err.max() < 1e-10, dict(zip(names, err))
    return got, names, effects


@pytest.fixture(scope="module")
def continuous(built_continuous):
    return built_continuous


def _beam_modes_file(path, bridge, moment_point="midspan_2"):
    """Our beam's modes (nodal values and slopes of the FE modes) and the modal
    moment of one point written as a modes file; returns that moment's row."""
    basis = modal.modal_basis(bridge)
    nodes = np.linspace(0.0, bridge.span, basis.elements + 1) if basis.nodes is None \
        else basis.nodes
    effects = load_effects.load_effects(bridge, basis)
    row = effects.modal[effects.keys.index((moment_point, "moment"))]
    x = next(p.x for p in effects.points if p.name == moment_point)
    modes_file.write_modes(path, nodes, basis.frequencies_hz, bridge.damping_ratio,
                           basis.nodal[0::2], basis.nodal[1::2],
                           moments={moment_point: (x, row)}, comment="continuous-3 beam")


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    folder = tmp_path_factory.mktemp("imported")
    beam_bridge = presets.continuous_3_bridge()
    csv = folder / "modes.csv"
    _beam_modes_file(csv, beam_bridge)
    bridge = Girder(spans=beam_bridge.spans, mass_per_length=beam_bridge.mass_per_length,
                    modes=beam_bridge.modes, modes_file=str(csv))
    spec = specs.bridge_spec(bridge, 2, name="ImportedBridge")
    fmu = build.ensure_fmu(spec, folder / "fmus")
    truth = crossing(_scenario(bridge))          # read while the file still exists
    mono = simulate_moving_loads(truth)
    effects = load_effects.load_effects(bridge, truth.basis)
    expected = load_effects.effect_arrays(effects, mono, corrected=False)
    csv.unlink()                                  # the FMU carries its own copy
    return bridge, fmu, truth, mono, effects, expected


def test_continuous_girder_fmu_is_the_monolithic_solver_and_load_effects(continuous):
    bridge, path = continuous
    got, names, effects = _check_against_monolithic(path, bridge, corrected=True)
    # the corrected pier moment is hogging and the reactions carry the axle loads
    assert got[:, names.index("support_1_moment")].min() < 0
    reactions = [n for n in names if n.endswith("_reaction")]
    total = got[:, [names.index(n) for n in reactions]].sum(axis=1)
    w = presets.teesta().vehicle
    both_on = slice(int(8 / (100 / 3.6) / DT), int(90 / (100 / 3.6) / DT))
    from vbi_cosim.core.vehicle import static_axle_loads
    np.testing.assert_allclose(total[both_on].mean(), static_axle_loads(w).sum(), rtol=0.05)


def test_imported_modes_fmu_runs_from_its_resources(imported):
    bridge, path, cross, mono, effects, expected = imported
    with zipfile.ZipFile(path) as z:
        carried = z.read(f"resources/{interface.MODES_RESOURCE}").decode()
        definition = json.loads(z.read(f"resources/{interface.BRIDGE_RESOURCE}"))
    assert "continuous-3 beam" in carried
    assert definition["modes_file"] == interface.MODES_RESOURCE
    assert definition["spans"] == [30.0, 40.0, 30.0]
    assert [k for k in effects.keys] == [("midspan_1", "deflection"),
                                         ("midspan_2", "deflection"),
                                         ("midspan_2", "moment"),
                                         ("midspan_3", "deflection")]
    names = ["p1_deflection", "p2_deflection", "midspan_deflection"] + _effect_names(effects)
    got = _drive(path, cross, names)
    want = np.column_stack([mono["front_displacement"], mono["rear_displacement"],
                            mono["midspan_displacement"]]
                           + [expected[n] for n in _effect_names(effects)])
    err = np.abs(got - want).max(axis=0) / np.abs(want).max(axis=0)
    assert err.max() < 1e-10, dict(zip(names, err))


def _dependencies(path):
    md = ET.fromstring(zipfile.ZipFile(path).read("modelDescription.xml"))
    names = [sv.get("name") for sv in md.find("ModelVariables")]
    out = {}
    for u in md.find("ModelStructure").find("Outputs"):
        deps = u.get("dependencies").split()
        out[names[int(u.get("index")) - 1]] = {names[int(d) - 1] for d in deps}
    return md, out


def test_layout_model_descriptions_units_parameters_and_plain_sums(continuous, imported):
    md, deps = _dependencies(continuous[1])
    units = {sv.get("name"): sv.find("Real").get("unit") for sv in md.find("ModelVariables")
             if sv.find("Real") is not None}
    assert units["support_1_moment"] == "N.m" and units["support_0_reaction"] == "N"
    nominal = {sv.get("name"): sv.find("Real").get("nominal")
               for sv in md.find("ModelVariables") if sv.find("Real") is not None}
    assert float(nominal["support_1_moment"]) == 1e5 * 40 / 4     # P L / 4, longest span
    assert float(nominal["support_0_reaction"]) == 1e5
    params = {sv.get("name") for sv in md.find("ModelVariables")
              if sv.get("causality") == "parameter"}
    assert params == {"damping_ratio", "elements", "modes", "condense_rotations", "beta",
                      "gamma", "substeps"}
    assert "Fixed at build time" in md.get("description")
    ipath = imported[1]
    assert validate_fmu(str(ipath)) == []
    md, deps = _dependencies(ipath)
    assert deps["midspan_2_moment"] == set()        # plain modal sum: the state only
    params = {sv.get("name") for sv in md.find("ModelVariables")
              if sv.get("causality") == "parameter"}
    assert params == {"modes", "beta", "gamma", "substeps"}


def test_spec_digest_covers_layout_and_resources(tmp_path):
    bridge = presets.continuous_3_bridge()
    a = specs.bridge_spec(bridge, 2)
    assert a.digest() == specs.bridge_spec(bridge, 2).digest()
    assert a.digest() != specs.bridge_spec(bridge, 3).digest()          # layout
    stiffer = dataclasses.replace(bridge, flexural_rigidity=7e10)
    assert a.digest() != specs.bridge_spec(stiffer, 2).digest()         # bridge.json
    other = specs.FmuSpec(a.model, start=a.start, layout=a.layout,
                          resources={**a.resources, "extra.txt": b"x"})
    assert a.digest() != other.digest()
    with pytest.raises(ValueError, match="contact_points"):
        specs.bridge_spec(bridge, 0)
    with pytest.raises(ValueError, match="not JSON"):
        specs.FmuSpec("ModalBridge", layout={"x": {1, 2}})
    with pytest.raises(ValueError, match="plain file name"):
        specs.FmuSpec("ModalBridge", resources={"../x": b""})


def test_exported_continuous_ssp_runs_as_the_monolithic_vbi_solver(built, tmp_path):
    """write_ssp of a continuous-3 scenario packs the layout-built bridge wired to
    the half-car; the master's iterated coupling of that SSP is the monolithic VBI
    solver (the same Newmark scheme, converged to 1e-10 each step), compared over
    the first 0.6 s (both axles on the deck from 0.26 s)."""
    from vbi_cosim.fmus.ssp_export import write_ssp
    from vbi_cosim.master import load_ssp, simulate
    from vbi_cosim.core.monolithic import simulate as monolithic
    sc = dataclasses.replace(_scenario(presets.continuous_3_bridge()),
                             run=Run(speed=100 / 3.6, time_step=DT))
    ssp = write_ssp(tmp_path / "c3.ssp", sc, fmu_dir=tmp_path / "fmus")
    with zipfile.ZipFile(ssp) as z:
        ssd = z.read("SystemStructure.ssd").decode()
        packed = z.read("resources/ModalBridge_bridge.fmu")
    assert 'startConnector="p1_deflection"' in ssd and 'endConnector="p2_contact_force"' in ssd
    assert 'name="span"' not in ssd                       # not the simple span's parameters
    with zipfile.ZipFile(__import__("io").BytesIO(packed)) as z:
        assert f"resources/{interface.BRIDGE_RESOURCE}" in z.namelist()
    system = load_ssp(ssp, tmp_path / "x")
    # scale floors of the iteration's tolerance, as the VBI co-simulation sets them
    # (master.vbi.cosim.nominal_values): the first deflection under an axle that
    # has just entered is tiny, and 1e-10 of itself is below round-off
    nominal = {"bridge.p1_deflection": 1e-3, "bridge.p2_deflection": 1e-3,
               "vehicle.axle1_contact_force": 1e5, "vehicle.axle2_contact_force": 1e5,
               "vehicle.axle1_position": 100.0, "vehicle.axle2_position": 100.0}
    run = simulate(system, step=DT, stop_time=0.6, coupling="iterative", nominal=nominal,
                   unzip_root=tmp_path / "u")
    assert run.success, run.message
    mono = monolithic(sc)
    effects = load_effects.load_effects(sc.bridge, modal.modal_basis(sc.bridge))
    truth = load_effects.effect_arrays(effects, mono, corrected=True)
    n = run.t.size
    np.testing.assert_allclose(run.t, mono.t[:n], atol=1e-12)
    for name, exact in (("midspan_deflection", mono["midspan_displacement"]),
                        ("p2_deflection", mono["rear_displacement"]),
                        ("support_1_moment", truth["support_1_moment"]),
                        ("midspan_1_moment", truth["midspan_1_moment"]),
                        ("support_1_reaction", truth["support_1_reaction"])):
        got = run[f"bridge.{name}"]
        scale = np.abs(exact[:n]).max()
        assert scale > 0 and np.abs(got - exact[:n]).max() < 1e-8 * scale, name


def test_bridge_definition_round_trips_segments_and_fixed_ends(tmp_path):
    from vbi_cosim.fmus.bridge_fmu import bridge_definition, bridge_from_definition
    from vbi_cosim.core.params import Segment
    haunched = Girder(spans=(20.0, 25.0), flexural_rigidity=(3e10, 3.5e10),
                      mass_per_length=8000.0, end_supports=("fixed", "pinned"),
                      segments=(Segment(17.0, 23.0, 6e10, 9500.0),), elements=30, modes=6)
    text = json.dumps(bridge_definition(haunched))         # JSON data
    assert bridge_from_definition(json.loads(text), tmp_path) == haunched
    simple = presets.teesta().bridge                        # a plain Bridge
    again = bridge_from_definition(json.loads(json.dumps(bridge_definition(simple))), tmp_path)
    assert again.is_simple and again.span == simple.span
    assert np.array_equal(modal.modal_basis(again).nodal, modal.modal_basis(simple).nodal)


def test_a_bad_parameter_of_the_layout_bridge_fails_initialisation_naming_it(continuous,
                                                                             capfd):
    from fmpy.fmi1 import FMICallException
    host = Host(continuous[1])
    s = host.new("bad", params={"elements": 3})       # 6 stretches need 6 elements
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert "Bridge.elements = 3" in capfd.readouterr().out


def test_export_of_an_imported_modes_bridge_packs_its_modes_file(tmp_path):
    """The default FMUs of the export are built without the bridge's start values
    (an imported-modes bridge has no EI for the simple span's parameters)."""
    from vbi_cosim.fmus.ssp_export import write_ssp
    beam_bridge = presets.continuous_3_bridge()
    csv = tmp_path / "modes.csv"
    _beam_modes_file(csv, beam_bridge)
    bridge = Girder(spans=beam_bridge.spans, modes=6, modes_file=str(csv))
    sc = dataclasses.replace(presets.continuous_3(), bridge=bridge)
    ssp = write_ssp(tmp_path / "m.ssp", sc, fmu_dir=tmp_path / "fmus")
    with zipfile.ZipFile(ssp) as z:
        packed = z.read("resources/ModalBridge_bridge.fmu")
        ssd = z.read("SystemStructure.ssd").decode()
    with zipfile.ZipFile(__import__("io").BytesIO(packed)) as z:
        assert z.read(f"resources/{interface.MODES_RESOURCE}") == csv.read_bytes()
    assert 'name="modes"' in ssd and 'name="damping_ratio"' not in ssd
    assert '<ssv:Integer value="6"' in ssd


def test_five_contact_points_in_process_are_the_monolithic_solver(tmp_path):
    """The class in-process (``layout``, ``start`` and the resources of the spec) with the
    five axles of the European tractor-semitrailer as moving constant forces."""
    from vbi_cosim.fmus.bridge_fmu import ModalBridge
    bridge = presets.continuous_3_bridge()
    sc = dataclasses.replace(_scenario(bridge), vehicle=presets.eu_5_axle())
    cross = crossing(sc)
    mono = simulate_moving_loads(cross)
    x, w = cross.positions, cross.vehicle.static_loads
    assert x.shape[1] == 5
    spec = specs.bridge_spec(bridge, 5)
    s = ModalBridge(instance_name="b", resources=str(spec.write_resources(tmp_path / "r")),
                    layout=spec.layout, start=spec.start)
    assert s._values["elements"] == 50                     # the bridge's, not Teesta's 40
    vr = {v.name: v.value_reference for v in s.vars.values()}
    ins = [vr[n] for k in range(1, 6) for n in layouts.contact_point_names(spec.layout, k)[:2]]
    outs = [vr[layouts.contact_point_names(spec.layout, k)[2]] for k in range(1, 6)] \
        + [vr["support_2_moment"]]
    s.setup_experiment(0.0)
    s.enter_initialization_mode()
    s.set_real(ins, [v for k in range(5) for v in (x[0, k], w[k])])
    s.exit_initialization_mode()
    rows = [s.get_real(outs)]
    for n in range(x.shape[0] - 1):
        s.set_real(ins, [v for k in range(5) for v in (x[n + 1, k], w[k])])
        assert s.do_step(n * DT, DT)
        rows.append(s.get_real(outs))
    got = np.array(rows)
    effects = load_effects.load_effects(bridge, cross.basis)
    truth = load_effects.effect_arrays(effects, mono)["support_2_moment"]
    wheels = mono.info["wheel_names"]
    expected = np.column_stack([mono[f"{wh}_displacement"] for wh in wheels] + [truth])
    err = np.abs(got - expected).max(axis=0) / np.abs(expected).max(axis=0)
    assert err.max() < 1e-10, err


def test_a_layout_build_is_reproducible_byte_for_byte(continuous, tmp_path):
    bridge, path = continuous
    again = build.ensure_fmu(specs.bridge_spec(bridge, 2), tmp_path)
    assert again.read_bytes() == path.read_bytes()
    assert build.fmu_guid(again) == build.guid_of(specs.bridge_spec(bridge, 2).digest())
