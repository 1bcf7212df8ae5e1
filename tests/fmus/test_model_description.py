"""modelDescription.xml: fmpy's validator, units, and dependencies that tell the truth."""
import zipfile
import xml.etree.ElementTree as ET

import pytest
from fmpy.validation import validate_fmu

from vbi_cosim.fmus import interface, parameters


CONTINUOUS = "ModalBridge(continuous-3)"
"""The ModalBridge built from a layout (specs.bridge_spec of continuous-3)."""
PLANAR = "PlanarVehicle(eu-5-axle)"
"""The PlanarVehicle built for the 5-axle truck (2 + 3 axles, tyre dashpots)."""
EVERY = interface.FMU_NAMES + (CONTINUOUS, PLANAR)


@pytest.fixture(scope="module")
def fmus(built, built_continuous, built_planar):
    return {**built, CONTINUOUS: built_continuous[1], PLANAR: built_planar[1]}


@pytest.mark.parametrize("name", EVERY)
def test_validate_fmu_reports_no_problem(fmus, name):
    assert validate_fmu(str(fmus[name])) == []


def _md(path):
    return ET.fromstring(zipfile.ZipFile(path).read("modelDescription.xml"))


@pytest.mark.parametrize("name", EVERY)
def test_every_real_has_a_defined_unit_and_a_description(fmus, name):
    md = _md(fmus[name])
    defined = {u.get("name") for u in md.find("UnitDefinitions")}
    for sv in md.find("ModelVariables"):
        assert sv.get("description")
        real = sv.find("Real")
        if real is not None:
            assert real.get("unit") in defined, sv.get("name")
    cs = md.find("CoSimulation")
    assert cs.get("canGetAndSetFMUstate") == "true"
    assert cs.get("canSerializeFMUstate") == "true"


def _dependencies(path):
    md = _md(path)
    names = [sv.get("name") for sv in md.find("ModelVariables")]
    out = {}
    for u in md.find("ModelStructure").find("Outputs"):
        deps = u.get("dependencies").split()
        out[names[int(u.get("index")) - 1]] = {names[int(d) - 1] for d in deps}
    return out


def test_planar_vehicle_dependencies(built_planar):
    """A contact force depends on its own axle's deck and road inputs (the rates
    too: the tyres have dashpots) and on nothing else; positions, contact flags
    and the DOFs on no input."""
    d = _dependencies(built_planar[1])
    for i in range(1, 6):
        a = f"axle{i}"
        assert d[f"{a}_contact_force"] == {f"{a}_deck_deflection", f"{a}_road_elevation",
                                           f"{a}_deck_deflection_rate", f"{a}_deck_slope",
                                           f"{a}_road_slope"}, a
        assert d[f"{a}_position"] == d[f"{a}_contact"] == set()
    for name in ("y_s", "theta", "theta_2", "y_t1", "y_t5", "body_acceleration"):
        assert d[name] == set(), name


def test_vehicle_dependencies(built):
    d = _dependencies(built[interface.VEHICLE])
    assert d["front_contact_force"] == {"front_deck_deflection", "front_road_elevation"}
    assert d["rear_contact_force"] == {"rear_deck_deflection", "rear_road_elevation"}
    for name in ("front_axle_position", "rear_axle_position", "y_s", "theta", "y_t1",
                 "y_t2", "body_acceleration"):
        assert d[name] == set(), name


def test_bridge_deflections_depend_on_positions_not_forces(built):
    d = _dependencies(built[interface.BRIDGE])
    assert d == {"front_deflection": {"front_axle_position"},
                 "rear_deflection": {"rear_axle_position"},
                 "midspan_deflection": set()}


def test_layout_bridge_effects_depend_on_every_position_and_force(built_continuous):
    """The mode-acceleration corrected effects contain the exact static response
    to the forces at their positions: algebraic in every contact input."""
    d = _dependencies(built_continuous[1])
    loads = {"p1_position", "p2_position", "p1_contact_force", "p2_contact_force"}
    assert d.pop("p1_deflection") == {"p1_position"}
    assert d.pop("p2_deflection") == {"p2_position"}
    assert d.pop("midspan_deflection") == set()
    assert set(d) == {"midspan_1_deflection", "midspan_1_moment", "midspan_2_deflection",
                      "midspan_2_moment", "midspan_3_deflection", "midspan_3_moment",
                      "support_0_reaction", "support_1_moment", "support_1_reaction",
                      "support_2_moment", "support_2_reaction", "support_3_reaction"}
    assert all(deps == loads for deps in d.values()), d


def test_road_dependencies(built):
    d = _dependencies(built[interface.ROAD])
    assert d == {"front_elevation": {"front_axle_position"},
                 "rear_elevation": {"rear_axle_position"}}


def test_start_values_are_the_teesta_preset():
    from vbi_cosim.core.presets import teesta
    expected = parameters.scenario_parameters(teesta())
    for comp, model in interface.COMPONENTS.items():
        for pname, value in expected[comp].items():
            # the HalfCarVehicle starts with linear tyres, for its existing users;
            # the preset has the package's default contact (unilateral)
            if pname in ("initial_front_axle_position", "unilateral_contact"):
                continue
            assert interface.variable(model, pname).start == pytest.approx(value), pname


PUBLISHED = {
    "HalfCarVehicle": (
        "body_mass pitch_inertia front_axle_mass rear_axle_mass front_suspension_stiffness "
        "rear_suspension_stiffness front_suspension_damping rear_suspension_damping "
        "front_tyre_stiffness rear_tyre_stiffness front_axle_distance rear_axle_distance "
        "speed initial_front_axle_position beta gamma substeps front_deck_deflection "
        "rear_deck_deflection front_road_elevation rear_road_elevation front_axle_position "
        "rear_axle_position front_contact_force rear_contact_force y_s theta y_t1 y_t2 "
        "body_acceleration unilateral_contact"),
    "ModalBridge": (
        "span flexural_rigidity mass_per_length damping_ratio elements modes "
        "condense_rotations beta gamma substeps front_axle_position rear_axle_position "
        "front_contact_force rear_contact_force front_deflection rear_deflection "
        "midspan_deflection"),
    "RoadProfile": (
        "road_class seed approach wavenumber_min wavenumber_max sample_spacing profile "
        "front_axle_position rear_axle_position front_elevation rear_elevation"),
}
"""The default FMUs' variables as published (other tools use these names), in
value-reference order."""


@pytest.mark.parametrize("model", interface.FMU_NAMES)
def test_the_default_fmus_keep_their_published_names_and_value_references(fmus, model):
    """The generated interface of each default FMU (one generator with the
    layout builds) is the published one, value references included."""
    md = _md(fmus[model])
    got = [(sv.get("name"), int(sv.get("valueReference"))) for sv in md.find("ModelVariables")]
    assert [name for name, _ in got] == PUBLISHED[model].split()
    assert [vr for _, vr in got] == list(range(len(got)))
    rear = interface.variable(interface.VEHICLE, "rear_axle_distance")
    assert rear.start == 1.5 and interface.variable(interface.VEHICLE,
                                                    "unilateral_contact").start is False
