"""The report of a scenario that is not the paper's: every sentence and table from
the scenario that ran, no paper number and no Teesta name; its numbers checked
against closed forms computed here."""
from __future__ import annotations

import math
import os

import pytest

from vbi_cosim.core.params import GRAVITY
from scenario_helpers import rows

# Two scenarios that differ from the preset in span, bridge, vehicle and speeds.
HALF_CAR = """
[bridge]
span = 30.0
flexural_rigidity = 2.0e10
mass_per_length = 9000.0
damping_ratio = 0.02
modes = 3
elements = 10

[vehicle]
model = "half-car"
body_mass = 12000.0
pitch_inertia = 40000.0
front_axle_mass = 500.0
rear_axle_mass = 800.0
front_suspension_stiffness = 300000.0
rear_suspension_stiffness = 600000.0
front_suspension_damping = 20000.0
rear_suspension_damping = 30000.0
front_tyre_stiffness = 1.2e6
rear_tyre_stiffness = 2.4e6
front_axle_distance = 2.5
rear_axle_distance = 1.5

[road]
approach = 20.0

[run]
time_step = 0.002

[study]
speeds_kmh = [50, 90]
speed_class = "B"
classes = ["B", "C"]
class_speed_kmh = 70
realisations = 3
cosim = false
traffic = false
"""

SPRUNG_MASS = """
[bridge]
span = 25.0
flexural_rigidity = 4.865e10
mass_per_length = 18358.0
damping_ratio = 0.01
modes = 4
elements = 12

[vehicle]
model = "sprung-mass"
mass = 5750.0
stiffness = 1.595e6
damping = 1.0e4

[road]
approach = 10.0

[run]
time_step = 0.002

[study]
speeds_kmh = [30, 110]
speed_class = "A"
classes = ["A", "B"]
class_speed_kmh = 110
realisations = 3
cosim = false
traffic = false
"""

FORBIDDEN = ("Teesta", "teesta", "H20", "paper", "Paper", "6.1 mm", "53.09", "129.38",
             "1.6 t", "18.6 t", "eq. 30", "Table 8", "AASHTO 2005", "Adhikary")


@pytest.fixture(scope="module", params=["half-car", "sprung-mass"])
def general(request, tmp_path_factory):
    from vbi_cosim.cli.main import main
    folder = tmp_path_factory.mktemp(request.param)
    cfg = folder / "study.toml"
    cfg.write_text(HALF_CAR if request.param == "half-car" else SPRUNG_MASS)
    out = folder / "out"
    assert main(["study", "--config", str(cfg), "--out", str(out), "--workers", "1",
                 "--quiet"]) == 0
    return request.param, str(out), (out / "report.md").read_text()


def test_no_paper_number_or_name(general):
    _, out, report = general
    for word in FORBIDDEN:
        assert word not in report, word
    for name in os.listdir(os.path.join(out, "tables")):
        assert not name.startswith("paper"), name
        text = open(os.path.join(out, "tables", name)).read()
        assert "paper" not in text, name
    assert "paper" not in open(os.path.join(out, "study.toml")).read()


def test_title_parameters_and_frequencies_are_the_scenarios(general):
    kind, _, report = general
    span, ei, m = (30.0, 2.0e10, 9000.0) if kind == "half-car" else (25.0, 4.865e10, 18358.0)
    f1 = math.pi / (2 * span**2) * math.sqrt(ei / m)
    title = report.splitlines()[0]
    assert title == (f"# Impact-factor study: {span:g} m simply supported span "
                     f"(f1 = {f1:.2f} Hz), {kind} of "
                     f"{(13.3 if kind == 'half-car' else 5.75):.1f} t")
    assert f"analytic f1 = {f1:.3f} Hz" in report
    assert f"| bridge | span | {span:g} | m |" in report.split("## Parameters")[1]
    if kind == "half-car":
        w1 = (12000 * 1.5 / 4.0 + 500) * GRAVITY
        w2 = (12000 * 2.5 / 4.0 + 800) * GRAVITY
        assert f"front {w1 / 1e3:.2f} kN, rear {w2 / 1e3:.2f} kN" in report
        assert "IM under the wheels vs speed, class B" in report
        assert "per road class, 70 km/h" in report
    else:
        assert f"static axle loads W_i: front {5750 * GRAVITY / 1e3:.2f} kN;" in report
        # one vertical DOF: its frequency sqrt(k / m) / (2 pi)
        assert f"{math.sqrt(1.595e6 / 5750) / (2 * math.pi):.2f} Hz" in report


def test_speeds_and_classes_are_the_scenarios(general):
    kind, out, _ = general
    speeds = [50.0, 90.0] if kind == "half-car" else [30.0, 110.0]
    assert [float(r["speed [km/h]"]) for r in rows(out, "im_under_wheels")] == speeds
    classes = ["B", "C"] if kind == "half-car" else ["A", "B"]
    assert [r["road class"] for r in rows(out, "im_by_class")] == classes


def test_static_reference_is_the_beam_formula(general):
    """The largest quasi-static midspan deflection of the axle loads, against the
    closed form of a simply supported beam under point loads (a few modes: 1 %)."""
    kind, out, _ = general
    if kind == "half-car":
        span, ei = 30.0, 2.0e10
        axles = [((12000 * 1.5 / 4.0 + 500) * GRAVITY, 0.0),
                 ((12000 * 2.5 / 4.0 + 800) * GRAVITY, 4.0)]
    else:
        span, ei = 25.0, 4.865e10
        axles = [(5750 * GRAVITY, 0.0)]

    def midspan(p, a):                       # load p at a, deflection at L/2 (a <= L/2 or not)
        b = min(a, span - a)
        return p * b * (3 * span**2 - 4 * b**2) / (48 * ei)

    best = max(sum(midspan(p, front - d) for p, d in axles if 0 <= front - d <= span)
               for front in [i * span / 2000 for i in range(2001 + 200)])
    got = float(rows(out, "static_reference")[0]["midspan [mm]"])
    assert got == pytest.approx(1e3 * best, rel=0.01)


def test_statistics_units_and_no_float_noise(general):
    _, out, _ = general
    stats = rows(out, "scenario_statistics")
    by = {r["response"]: r for r in stats if r["scenario"] == "smooth"}
    assert by["deflection_max_midspan"]["unit"] == "mm"
    assert 0.1 < float(by["deflection_max_midspan"]["mean"]) < 20          # mm, not m
    assert by["force_max_front"]["unit"] == "kN" and by["im_midspan"]["unit"] == "%"
    for name in os.listdir(os.path.join(out, "tables")):
        text = open(os.path.join(out, "tables", name)).read()
        assert "0000000000" not in text and "9999999999" not in text, name


def test_negative_im_is_explained(general):
    _, _, report = general
    assert "A negative IM means that the dynamic maximum stayed below the static one" in report


def test_the_paper_comparison_needs_the_papers_bridge_vehicle_and_speeds():
    from dataclasses import replace

    from vbi_cosim.core.presets import teesta
    from vbi_cosim.study import StudySettings
    from vbi_cosim.study.paper import is_paper_scenario

    base, settings = teesta(), StudySettings()
    assert is_paper_scenario(base, settings)
    assert is_paper_scenario(replace(base, bridge=replace(base.bridge, modes=3, elements=10)),
                             replace(settings, speeds_kmh=(60.0, 100.0), classes=("C-D",)))
    assert not is_paper_scenario(replace(base, bridge=replace(base.bridge, span=49.0)), settings)
    assert not is_paper_scenario(
        replace(base, vehicle=replace(base.vehicle, body_mass=16000.0)), settings)
    assert not is_paper_scenario(base, replace(settings, speeds_kmh=(40.0, 70.0)))
    assert not is_paper_scenario(base, replace(settings, speed_class="B"))
    assert not is_paper_scenario(base, replace(settings, class_speed_kmh=60.0))


def test_hypotheses_refused_for_another_scenario(tmp_path, capsys):
    from vbi_cosim.cli.main import main
    cfg = tmp_path / "s.toml"
    cfg.write_text(HALF_CAR)
    assert main(["study", "--config", str(cfg), "--out", str(tmp_path / "o"),
                 "--paper-hypotheses", "2", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--paper-hypotheses: only for the paper's scenario" in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
