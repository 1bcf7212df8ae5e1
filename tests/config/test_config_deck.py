"""``[bridge] girders`` and ``lanes`` of a config file (a deck), with ``[[vehicles]]
lane = k``: read over a line-bridge preset, written and read back; bad values named;
the CLI runs it monolithic and refuses the co-simulation."""
import json
import subprocess
import tomllib

import pytest
from entry_point import VBI_COSIM

from vbi_cosim.config import ConfigError, scenario_from_dict, scenario_to_toml
from vbi_cosim.core.params import Girder, Girders, Lane
from vbi_cosim.core.presets import preset, teesta_deck_bridge

SECTION = {"count": 5, "spacing": 2.422, "flexural_rigidity": 6.96e10,
           "mass_per_length": 6818.5, "torsional_rigidity": 7.08e8,
           "torsional_inertia": 4364.0, "slab_flexural_rigidity": 2.267e7,
           "slab_torsional_rigidity": 1.889e7}
DECK = {"bridge": {"spans": [50.0], "elements": 20, "modes": 8, "girders": SECTION,
                   "lanes": [{"y": -1.8}, {"y": 1.8}]},
        "vehicles": [{"preset": "h20-44", "lane": 0},
                     {"preset": "h20-44", "lane": 1, "direction": -1}]}


def test_a_deck_over_a_line_preset_round_trips():
    s = scenario_from_dict(DECK, preset("teesta"))
    b = s.bridge
    assert isinstance(b, Girder) and b.girders == Girders(**SECTION)
    assert b.flexural_rigidity is None and b.mass_per_length is None   # the girders'
    assert b.lanes == (Lane(-1.8), Lane(1.8)) and b.lane_lines == (-1.8, 1.8)
    assert [tv.lane for tv in s.vehicles] == [0, 1]
    text = scenario_to_toml(s)
    assert "lanes = [{y = -1.8}, {y = 1.8}]" in text
    assert scenario_from_dict(tomllib.loads(text)) == s


def test_the_deck_preset_round_trips_with_its_citation():
    from dataclasses import replace
    s = replace(preset("teesta"), bridge=teesta_deck_bridge(modes=4))
    back = scenario_from_dict(tomllib.loads(scenario_to_toml(s)))
    assert back.bridge == s.bridge and "assumed" in back.bridge.girders.citation.lower()


@pytest.mark.parametrize("change, message", [
    ({"lanes": [{"y": 6.0}]}, r"lanes\[0\].y = 6.0"),
    ({"lanes": [{"x": 1.0}]}, "is not a table"),
    ({"girders": dict(SECTION, count=1)}, "Girders.count = 1"),
    ({"girders": dict(SECTION, depth=2.0)}, "unknown key.*depth"),
    ({"elements": 21}, "Bridge.elements = 21")])
def test_bad_deck_values_are_named(change, message):
    doc = {"bridge": dict(DECK["bridge"], **change)}
    with pytest.raises((ConfigError, ValueError), match=message):
        scenario_from_dict(doc, preset("teesta"))


def test_a_vehicle_beyond_the_lanes_is_named():
    doc = dict(DECK, vehicles=[{"preset": "h20-44", "lane": 2}])
    with pytest.raises((ConfigError, ValueError), match="lane = 2"):
        scenario_from_dict(doc, preset("teesta"))


def _toml(doc) -> str:
    s = scenario_from_dict(doc, preset("teesta"))
    return scenario_to_toml(s)


def test_the_cli_runs_a_deck_and_refuses_its_cosimulation(tmp_path):
    config = tmp_path / "deck.toml"
    config.write_text(_toml(DECK))
    if VBI_COSIM is None:
        pytest.skip("the vbi-cosim console script is not installed")
    cli = [VBI_COSIM, "simulate", "--config", str(config), "--modes", "8"]
    done = subprocess.run(cli + ["--out", str(tmp_path / "out")], capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    points = json.loads((tmp_path / "out" / "summary.json").read_text())["points"]
    assert points["girder_1_midspan_1"]["y_m"] == pytest.approx(-2 * 2.422)
    shares = [points[f"girder_{g}_midspan_1"]["moment"]["static_share"] for g in range(1, 6)]
    assert sum(shares) == pytest.approx(1.0, rel=1e-9)
    refused = subprocess.run(cli + ["--method", "cosim", "--out", str(tmp_path / "o2")],
                             capture_output=True, text=True)
    assert refused.returncode == 2 and "monolithic only" in refused.stderr
    assert "Traceback" not in refused.stderr
