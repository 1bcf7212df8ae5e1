"""summary.json ``points``: the load effects of a run (mode-acceleration corrected),
the same from a result without modal coordinates (the co-simulation's, q
re-integrated from its contact forces), and the imported-modes method named."""
from dataclasses import replace

import numpy as np
import pytest

from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.load_effects import crossing_load_effects
from vbi_cosim.metrics import EFFECTS_CORRECTED, summary
from vbi_cosim.core.monolithic import simulate_vbi, static_crossing
from vbi_cosim.core.params import KMH, Girder, Road, Run, Scenario
from vbi_cosim.core.presets import h20_44
from vbi_cosim.core.results import Result


def two_span_run():
    bridge = Girder(spans=(20.0, 24.0), flexural_rigidity=2e10, mass_per_length=1.2e4,
                    elements=22, modes=8)
    s = Scenario(bridge=bridge, vehicle=h20_44(), road=Road("B", seed=4, approach=10.0),
                 run=Run(speed=72 * KMH, time_step=0.002))
    c = crossing(s)
    return c, simulate_vbi(c), static_crossing(c)


def test_points_of_the_summary_are_the_corrected_load_effects():
    c, result, static = two_span_run()
    info = summary(result, static, crossing=c)
    assert info["effects_method"] == EFFECTS_CORRECTED
    dyn, sta, points = crossing_load_effects(c, result, static)
    assert info["points"] == points
    assert set(points) == {"midspan_1", "midspan_2", "support_0", "support_1", "support_2"}
    pier = points["support_1"]
    assert pier["x_m"] == 20.0 and set(pier) == {"x_m", "moment", "reaction"}
    m = pier["moment"]
    # hogging governs: the IM is taken on the minima
    assert abs(m["static_min"]) > abs(m["static_max"])
    assert m["impact_factor"] == pytest.approx(m["min"] / m["static_min"] - 1, rel=1e-12)
    d = points["midspan_2"]["deflection"]
    assert d["impact_factor"] == pytest.approx(d["min"] / d["static_min"] - 1, rel=1e-12)
    assert d["max"] == pytest.approx(np.max(dyn["midspan_2_deflection"]), rel=1e-12)
    # the reactions of the static crossing carry the axle loads
    total = sum(result.info["static_axle_loads"])
    reactions = sum(sta[f"support_{j}_reaction"] for j in range(3))
    inside = (static["rear_position"] > 0) & (static["front_position"] < 44)
    np.testing.assert_allclose(reactions[inside], total, rtol=1e-9)


def test_a_result_without_modal_coordinates_gets_them_reintegrated():
    c, result, static = two_span_run()
    arrays = {k: v for k, v in result.arrays.items() if k != "q"}
    no_q = Result(result.t, arrays, {k: result.units[k] for k in arrays}, info=result.info)
    info = summary(no_q, static, crossing=c)
    assert "re-integrated" in info["effects_method"]
    ref = summary(result, static, crossing=c)["points"]
    for name, entry in ref.items():
        for effect, values in entry.items():
            if effect == "x_m":
                continue
            for k, v in values.items():
                scale = max(abs(values["static_max"]), abs(values["static_min"]))
                assert info["points"][name][effect][k] == pytest.approx(
                    v, abs=1e-9 * scale if k != "impact_factor" else 1e-9), (name, effect, k)
    # another time grid: said, not guessed
    short = Result(result.t[:-1], {k: v[:-1] for k, v in arrays.items()},
                   {k: result.units[k] for k in arrays}, info=result.info)
    info = summary(short, static, crossing=c)
    assert info["points"] is None and "time grid" in info["effects_method"]


def test_a_single_span_with_an_odd_mesh_says_why_it_has_no_points():
    from vbi_cosim.core.presets import teesta
    s = teesta()
    s = replace(s, bridge=replace(s.bridge, elements=15, modes=4),
                run=replace(s.run, time_step=0.005))
    c = crossing(s)
    info = summary(simulate_vbi(c), static_crossing(c), crossing=c)
    assert info["points"] is None and "even Bridge.elements" in info["effects_method"]
