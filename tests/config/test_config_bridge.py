"""``[bridge]`` of a config file: girders (spans, per-span sections, segments, end
supports) and imported modes, written and read back; bad values named."""
import tomllib

import pytest

from vbi_cosim.core import beam
from vbi_cosim.config import ConfigError, load_config, scenario_from_dict, scenario_to_toml
from vbi_cosim.core.modal import modal_basis
from vbi_cosim.core.modes_file import write_modes
from vbi_cosim.core.params import Bridge, Girder, Segment
from vbi_cosim.core.presets import preset

GIRDER = {"spans": [20.0, 30.0], "flexural_rigidity": [7e10, 8e10],
          "mass_per_length": 7000.0, "end_supports": ["pinned", "fixed"],
          "segments": [{"from": 17.0, "to": 23.0, "flexural_rigidity": 1.2e11,
                        "mass_per_length": 9000.0}]}


def test_girder_keys_make_a_girder_that_round_trips():
    s = scenario_from_dict({"bridge": GIRDER}, preset("teesta"))
    b = s.bridge
    assert isinstance(b, Girder)
    assert b.span == 50.0 and b.spans == (20.0, 30.0)
    assert b.flexural_rigidity == (7e10, 8e10) and b.mass_per_length == 7000.0
    assert b.end_supports == ("pinned", "fixed")
    assert b.segments == (Segment(17.0, 23.0, 1.2e11, 9000.0),)
    assert b.damping_ratio == preset("teesta").bridge.damping_ratio   # from the base
    text = scenario_to_toml(s)
    assert "segments = [{from = 17.0, to = 23.0," in text
    assert "end_supports = [\"pinned\", \"fixed\"]" in text
    assert "\nspan =" not in text                # derived from spans, not written
    assert scenario_from_dict(tomllib.loads(text)).bridge == b


def test_single_span_stays_a_plain_bridge_and_replaces_a_girder_base():
    teesta = preset("teesta")
    doc = tomllib.loads(scenario_to_toml(teesta))
    assert "spans" not in doc["bridge"] and "end_supports" not in doc["bridge"]
    for base in (None, preset("continuous-3")):
        b = scenario_from_dict(doc, base).bridge
        assert type(b) is Bridge and b == teesta.bridge
    # spans alone over a one-span base: the deck length follows from them
    b = scenario_from_dict({"bridge": {"spans": [25.0, 25.0]}}, teesta).bridge
    assert b.span == 50.0 and b.supports == (0.0, 25.0, 50.0)
    # one word for both ends
    b = scenario_from_dict({"bridge": {"end_supports": "fixed"}}, teesta).bridge
    assert b.end_supports == ("fixed", "fixed") and b.spans == ()


@pytest.mark.parametrize("change, named", [
    ({"segments": [{"from": 40.0, "to": 55.0, "flexural_rigidity": 1e11,
                    "mass_per_length": 8e3}]}, "ends beyond the deck"),
    ({"flexural_rigidity": [7e10, 8e10, 9e10]}, "one per span (2 spans)"),
    ({"mass_per_length": [7e3]}, "Bridge.mass_per_length"),
    ({"end_supports": "clamped"}, "Bridge.end_supports = 'clamped'"),
    ({"segments": [{"from": 1.0, "to": 2.0, "EI": 1.0}]}, "unknown key(s) EI"),
    ({"spanz": [1.0]}, "[bridge] spanz: unknown key"),
])
def test_bad_bridge_values_are_named(change, named):
    with pytest.raises(ValueError) as err:
        scenario_from_dict({"bridge": dict(GIRDER, **change)}, preset("teesta"))
    assert named in str(err.value)


def write_girder_modes(path, bridge):
    basis = modal_basis(bridge)
    write_modes(path, beam.mesh(bridge).nodes, basis.frequencies_hz, bridge.damping_ratio,
                basis.nodal[0::2], basis.nodal[1::2])


def test_modes_file_is_found_beside_the_config_and_bad_lines_are_named(tmp_path):
    girder = Girder(spans=(20.0, 30.0), flexural_rigidity=7e10, mass_per_length=7e3,
                    elements=25, modes=6)
    write_girder_modes(tmp_path / "modes.csv", girder)
    cfg = tmp_path / "bridge.toml"
    cfg.write_text('[bridge]\nspans = [20.0, 30.0]\nmodes_file = "modes.csv"\n'
                   'mass_per_length = 7000.0\nmodes = 6\n')
    b = load_config(str(cfg), preset("teesta")).bridge
    assert isinstance(b, Girder) and b.modes_file == str(tmp_path / "modes.csv")
    assert modal_basis(b).frequencies_hz == pytest.approx(
        modal_basis(girder).frequencies_hz, rel=1e-12)
    lines = (tmp_path / "modes.csv").read_text().splitlines()
    lines[4] = lines[4].replace(lines[4].split(",")[3], "nan", 1)
    (tmp_path / "modes.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError, match=r"modes_file = .*modes.csv.*line 5"):
        load_config(str(cfg), preset("teesta"))
    cfg.write_text('[bridge]\nspans = [20.0, 30.0]\nmodes_file = "missing.csv"\n')
    with pytest.raises(ConfigError, match="missing.csv.*cannot be read"):
        load_config(str(cfg), preset("teesta"))
