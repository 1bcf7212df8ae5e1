"""The study on a continuous girder and on imported modes: the IM of every load
effect at every output point beside the code values computed per effect, and the
quasi-static moment convergence with and without the mode-acceleration form."""
from __future__ import annotations

import os

import numpy as np
import pytest
from scenario_helpers import rows

FAST = """
[bridge]
modes = 6
elements = 24

[road]
approach = 10.0

[run]
time_step = 0.01

[study]
speeds_kmh = [90.0]
classes = ["A-B"]
class_speed_kmh = 90.0
realisations = 2
cosim = false
traffic = false
"""


@pytest.fixture(scope="module")
def girder_study(tmp_path_factory):
    from vbi_cosim.cli.main import main
    folder = tmp_path_factory.mktemp("c3")
    (folder / "study.toml").write_text(FAST)
    out = folder / "out"
    assert main(["study", "--preset", "continuous-3", "--config", str(folder / "study.toml"),
                 "--out", str(out), "--workers", "1", "--quiet"]) == 0
    return str(out), (out / "report.md").read_text()


def test_points_table_has_every_effect_and_the_codes_per_effect(girder_study):
    out, report = girder_study
    assert "## Load effects at the output points" in report
    assert "continuous girder 30 + 40 + 30 m" in report
    table = {(r["point"], r["effect"]): r for r in rows(out, "im_points")}
    assert set(table) == {("midspan_1", "deflection"), ("midspan_1", "moment"),
                          ("midspan_2", "deflection"), ("midspan_2", "moment"),
                          ("midspan_3", "deflection"), ("midspan_3", "moment"),
                          ("support_0", "reaction"), ("support_1", "moment"),
                          ("support_1", "reaction"), ("support_2", "moment"),
                          ("support_2", "reaction"), ("support_3", "reaction")}
    pier = table[("support_1", "moment")]
    assert pier["sign"] == "hogging" and float(pier["static"]) < 0
    # AASHTO Standard: 50 / (L/0.3048 + 125), L = 35 m over the pier, 40 m at midspan 2
    assert float(pier["AASHTO Std L [m]"]) == 35.0
    assert float(pier["AASHTO Std [%]"]) == pytest.approx(20.848153, abs=1e-5)
    mid = table[("midspan_2", "moment")]
    assert float(mid["AASHTO Std [%]"]) == pytest.approx(19.513444, abs=1e-5)
    assert float(mid["CSA S6 [%]"]) == 30.0 and float(mid["AASHTO LRFD [%]"]) == 33.0
    assert float(pier["JTG f [Hz]"]) > float(mid["JTG f [Hz]"])       # f2 for the pier
    assert int(pier["n"]) == 2


def test_points_im_is_the_governing_ratio_of_the_runs(girder_study):
    """The table's IM recomputed from independent crossings of the same seeds."""
    from dataclasses import replace

    from vbi_cosim.core.crossing import crossing
    from vbi_cosim.core.load_effects import crossing_load_effects
    from vbi_cosim.core.monolithic import simulate_vbi, static_crossing
    from vbi_cosim.study import load_study_config
    from vbi_cosim.core.road import realisation_seeds
    out, _ = girder_study
    folder = os.path.dirname(out)
    base, settings = load_study_config(os.path.join(folder, "study.toml"), "continuous-3")
    s = replace(base, road=replace(base.road, road_class="A-B"),
                run=replace(base.run, speed=90 / 3.6))
    ims = []
    for seed in realisation_seeds(settings.seed, 2):
        c = crossing(replace(s, road=replace(s.road, seed=seed)))
        _, _, points = crossing_load_effects(c, simulate_vbi(c), static_crossing(c))
        ims.append(points["support_2"]["moment"]["impact_factor"])
    row = next(r for r in rows(out, "im_points")
               if r["point"] == "support_2" and r["effect"] == "moment")
    assert float(row["IM mean [%]"]) == pytest.approx(100 * np.mean(ims), abs=1e-9)


def test_moment_convergence_shows_the_correction(girder_study):
    out, report = girder_study
    conv = rows(out, "moment_convergence")
    assert "Quasi-static moment vs number of modes" in report
    at = {(int(r["modes"]), r["point"]): r for r in conv}
    # the plain modal sum of the pier moment is far off with 2 modes, the corrected
    # form is the FE static moment (the 0.5 % requirement) at any mode count
    assert abs(float(at[(2, "support_1")]["plain modal sum error [%]"])) > 5.0
    for r in conv:
        assert abs(float(r["mode-acceleration error [%]"])) < 0.5
    errors = [abs(float(at[(n, "midspan_2")]["plain modal sum error [%]"]))
              for n in (2, 6, 20)]
    assert errors == sorted(errors, reverse=True) and errors[-1] > 0.5


def test_study_runs_on_imported_modes(tmp_path):
    from vbi_cosim.core import beam
    from vbi_cosim.cli.main import main
    from vbi_cosim.core.modal import modal_basis
    from vbi_cosim.core.modes_file import write_modes
    from vbi_cosim.core.presets import continuous_3_bridge
    girder = continuous_3_bridge()
    basis = modal_basis(girder)
    write_modes(tmp_path / "modes.csv", beam.mesh(girder).nodes, basis.frequencies_hz, 0.05,
                basis.nodal[0::2], basis.nodal[1::2])
    text = FAST.replace("[bridge]\nmodes = 6\nelements = 24\n",
                        '[bridge]\nspans = [30.0, 40.0, 30.0]\nmodes_file = "modes.csv"\n'
                        "modes = 6\n")
    (tmp_path / "study.toml").write_text(text)
    out = tmp_path / "out"
    assert main(["study", "--preset", "continuous-3", "--config", str(tmp_path / "study.toml"),
                 "--out", str(out), "--workers", "1", "--quiet"]) == 0
    report = (out / "report.md").read_text()
    assert "imported modes" in report
    effects = {(r["point"], r["effect"]) for r in rows(str(out), "im_points")}
    assert effects == {("midspan_1", "deflection"), ("midspan_2", "deflection"),
                       ("midspan_3", "deflection")}
    assert not (out / "tables" / "moment_convergence.csv").exists()
