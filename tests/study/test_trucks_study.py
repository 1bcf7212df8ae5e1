"""The study with a truck preset (``--vehicle``): per-axle tables and figures, the
realisations that lift off computed with unilateral tyres (checked against the
solver run here), and the report's lift-off section."""
from __future__ import annotations

import os
from dataclasses import replace

import pytest

from vbi_cosim.core.crossing import crossing
from vbi_cosim.metrics import impact_factors
from vbi_cosim.core.monolithic import simulate_vbi, static_crossing
from vbi_cosim.core.road import realisation_seed
from scenario_helpers import rows

STUDY = """
[bridge]
modes = 3
elements = 12

[road]
approach = 10.0

[run]
time_step = 0.004

[study]
speeds_kmh = [90]
speed_class = "A-B"
classes = ["A-B", "D-E"]
class_speed_kmh = 90
realisations = 2
cosim = false
traffic = false
"""


@pytest.fixture(scope="module")
def truck_study(tmp_path_factory):
    from vbi_cosim.cli.main import main
    folder = tmp_path_factory.mktemp("truck")
    cfg = folder / "study.toml"
    cfg.write_text(STUDY)
    out = folder / "out"
    assert main(["study", "--config", str(cfg), "--vehicle", "hs20-44", "--out", str(out),
                 "--workers", "1", "--quiet"]) == 0
    return cfg, out, (out / "report.md").read_text()


def test_per_axle_tables_and_the_lift_off_section(truck_study):
    _, out, report = truck_study
    assert "hs20-44 of" in report.splitlines()[0]
    assert "| IM axle3 mean [%] |" in report or "IM axle3 mean [%]" in report
    assert "3 axles" in report                                    # design codes
    lift = {(r["scenario"], r["road class"]): r for r in rows(out, "lift_off")}
    assert lift[("rough", "D-E")]["tyre contact"] == "unilateral"
    assert int(lift[("rough", "D-E")]["realisations with lift-off"]) >= 1
    assert lift[("rough", "A-B")]["realisations with lift-off"] == "0"
    assert "## Tyre contact and lift-off" in report
    assert "default rough class D-E at 90 km/h (unilateral)" in report
    for f in ("contact_force_vs_position.png", "road_classes.png", "im_distribution.png"):
        assert os.path.getsize(os.path.join(out, "figures", f)) > 0


def test_lifted_realisations_are_unilateral_runs(truck_study):
    """The D-E records against the unilateral solver run here on the same seed,
    and not the linear tyre's numbers."""
    from vbi_cosim.config import load_config
    from vbi_cosim.core.presets import teesta, vehicle_preset
    from vbi_cosim.core.unilateral import simulate_vbi_unilateral
    cfg, out, _ = truck_study
    base = replace(load_config(str(cfg), teesta()), vehicle=vehicle_preset("hs20-44"))
    recs = [r for r in rows(out, "realisations")
            if r["road class"] == "D-E" and r["variant"] == "default"]
    assert recs
    for i, rec in enumerate(recs):
        s = replace(base, road=replace(base.road, road_class="D-E",
                                       seed=realisation_seed(2021, i)),
                    run=replace(base.run, speed=25.0))
        c = crossing(s)
        static = static_crossing(c)
        uni = impact_factors(simulate_vbi_unilateral(c), static)["midspan"]
        lin = impact_factors(simulate_vbi(c), static)["midspan"]
        key = next(k for k in rec if k.startswith("IM midspan"))
        assert float(rec[key]) == pytest.approx(100 * uni, abs=1e-9)
        if rec["lift-off"] == "True":
            assert abs(uni - lin) > 1e-6
