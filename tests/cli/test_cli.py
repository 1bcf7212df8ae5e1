"""The command line end to end, through the installed entry point."""
import csv
import json
import math
import os
import subprocess
import sys

import pytest
from entry_point import VBI_COSIM

EXE = VBI_COSIM
CMD = [EXE] if EXE else [sys.executable, "-m", "vbi_cosim.cli.main"]


def run(*args, cwd=None):
    return subprocess.run(CMD + list(args), capture_output=True, text=True, cwd=cwd,
                          timeout=300)


def test_simulate_teesta_writes_timeseries_and_summary(tmp_path):
    out = tmp_path / "o"
    r = run("simulate", "--speed", "100", "--dt", "0.002", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "midspan deflection" in r.stdout and "km/h" in r.stdout
    summary = json.loads((out / "summary.json").read_text())
    for key in ("method", "speed_kmh", "road_class", "seed", "time_step", "frequencies_hz",
                "static_axle_loads_n", "static", "dynamic", "impact_factor",
                "contact_force_increase", "wheel_lift_off"):
        assert key in summary
    assert summary["speed_kmh"] == pytest.approx(100.0)
    assert summary["static_axle_loads_n"]["front"] == pytest.approx(53085, abs=1)
    assert summary["frequencies_hz"][0] == pytest.approx(2.0074, abs=1e-3)
    im = summary["impact_factor"]["midspan"]
    assert im == pytest.approx(summary["dynamic"]["midspan_max_m"]
                               / summary["static"]["midspan_max_m"] - 1, rel=1e-12)
    with open(out / "timeseries.csv") as f:
        header = next(csv.reader(f))
        rows = sum(1 for _ in f)
    assert header[0] == "t_s" and "midspan_displacement_m" in header
    assert "front_force_N" in header and "rear_position_m" in header
    # approach 50 m + span 50 m + wheelbase 5.3 m at 100 km/h, dt = 2 ms, plus t = 0
    assert rows == math.ceil((50 + 50 + 5.3) / (100 / 3.6) / 0.002 - 1e-9) + 1


def test_config_prints_a_toml_that_round_trips(tmp_path):
    r = run("config", "--preset", "teesta")
    assert r.returncode == 0
    path = tmp_path / "c.toml"
    path.write_text(r.stdout.replace('class = "none"', 'class = "A-B"'))
    r2 = run("config", "--config", str(path))
    assert r2.returncode == 0 and 'class = "A-B"' in r2.stdout


BAD = [
    (["--config", "missing.toml"], "missing.toml"),
    (["--speed", "-5"], "--speed"),
    (["--road", "Z"], "--road 'Z'"),
    (["--modes", "500"], "--modes 500"),
    (["--dt", "0"], "--dt 0"),
]


@pytest.mark.parametrize("args,named", BAD)
def test_bad_input_exits_2_with_one_line_and_no_output(tmp_path, args, named):
    out = tmp_path / "o"
    r = run("simulate", *args, "--out", str(out))
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and named in lines[0], r.stderr
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.parametrize("text,named", [
    ("[bridge\nspan = 1", "invalid TOML"),
    ("[bridge]\nspan = -50.0\n", "[bridge] span"),
    ("[bridge]\nspann = 50.0\n", "spann"),
    ("[road]\nclass = 'Q'\n", "[road] class = 'Q'"),
    ("[wheels]\nx = 1\n", "wheels"),
    ("[vehicle]\nmodel = 'tank'\n", "tank"),
])
def test_bad_config_file_exits_2_naming_the_problem(tmp_path, text, named):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    r = run("simulate", "--config", str(path), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and named in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "o").exists()


def test_help_is_fast_and_lists_simulate():
    r = run("--help")
    assert r.returncode == 0 and "simulate" in r.stdout


@pytest.mark.parametrize("command", ["simulate", "study"])
def test_unwritable_out_names_the_option(tmp_path, command):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    for bad in (str(blocker / "sub"), "/proc/vbi-cosim-test"):
        r = run(command, "--out", bad, "--quiet" if command == "study" else "--speed=80")
        assert r.returncode == 2 and "Traceback" not in r.stderr
        line = r.stderr.strip()
        assert line.startswith(f"vbi-cosim {command}: error: --out {bad!r}: cannot create"), line
        assert len(line.splitlines()) == 1


def test_config_has_units_and_a_study_section_that_simulate_ignores(tmp_path):
    r = run("config")
    assert r.returncode == 0
    lines = r.stdout.splitlines()
    assert "span = 50.0                                  # m" in lines
    assert any(x.startswith("speed_kmh = 80.0") and x.endswith("# km/h") for x in lines)
    assert any(x.startswith("[study]") for x in lines)
    assert any(x.startswith("realisations = 100") for x in lines)
    path = tmp_path / "both.toml"
    path.write_text(r.stdout.replace("realisations = 100", "realisations = 2"))
    s = run("simulate", "--config", str(path), "--dt", "0.004", "--out", str(tmp_path / "o"))
    assert s.returncode == 0, s.stderr
    from vbi_cosim.study import load_study_config
    assert load_study_config(str(path))[1].realisations == 2


@pytest.mark.parametrize("text,allowed,absent", [
    ("[run]\nsped_kmh = 80\n", "speed_kmh", "speed,"),
    ("[road]\nclas = 'A'\n", "allowed: class,", "road_class"),
])
def test_the_allowed_keys_listed_are_the_keys_a_file_uses(tmp_path, text, allowed, absent):
    path = tmp_path / "c.toml"
    path.write_text(text)
    r = run("simulate", "--config", str(path), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and allowed in r.stderr and absent not in r.stderr, r.stderr


def test_run_speed_names_speed_kmh(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[run]\nspeed = 60\n")
    r = run("simulate", "--config", str(path), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "give speed_kmh" in r.stderr


def test_measured_profile_is_named_and_refused_by_the_study(tmp_path):
    (tmp_path / "road.csv").write_text("x_m,elevation_m\n-60,0\n0,0.002\n60,0\n")
    cfg = tmp_path / "c.toml"
    cfg.write_text('[road]\nprofile = "road.csv"\n[run]\ntime_step = 0.004\n')
    r = run("simulate", "--config", str(cfg), "--out", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    assert f"road measured profile {tmp_path / 'road.csv'}" in r.stdout.splitlines()[0]
    s = run("study", "--config", str(cfg), "--out", str(tmp_path / "s"), "--quiet")
    assert s.returncode == 2 and "[road] profile" in s.stderr and "simulate" in s.stderr
    assert not (tmp_path / "s").exists()


def test_version():
    from importlib.metadata import version
    r = run("--version")
    assert r.returncode == 0 and r.stdout.strip() == f"vbi-cosim {version('vbi-cosim')}"


def test_every_option_of_every_command_has_help():
    import argparse

    from vbi_cosim.cli.main import build_parser
    sub = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)][0]
    missing = [f"{name} {a.option_strings or a.dest}" for name, p in sub.choices.items()
               for a in p._actions if not a.help and not isinstance(a, argparse._HelpAction)]
    assert not missing
    assert {"simulate", "config", "study", "bench"} <= set(sub.choices)


def test_bench_marks_a_missed_target():
    from vbi_cosim.bench import target
    assert target("<= 20 us/step", True) == "(target: <= 20 us/step: met)"
    assert target("<= 20 us/step", False).endswith(": MISSED)")


@pytest.mark.parametrize("us_per_step,mark", [(15.0, "met"), (25.0, "MISSED")])
def test_bench_report_marks_the_single_crossing_target(monkeypatch, us_per_step, mark):
    import io

    from vbi_cosim import bench
    steps = 1000
    fake = {"steps": steps, "reference": bench.Timing(steps * 200e-6, 0.1, 3),
            "fast": bench.Timing(steps * us_per_step * 1e-6, 0.01, 3)}
    monkeypatch.setattr(bench, "single_crossing", lambda base, quick: fake)
    out = io.StringIO()
    bench.report(quick=True, sections=(1,), out=out)
    line = [x for x in out.getvalue().splitlines() if "target" in x][0]
    assert line.endswith(f"integrate_vbi <= 20 us/step: {mark})")


def test_simulate_continuous_girder_and_modes_file_print_the_points(tmp_path):
    """The continuous-3 preset and a config with a modes file print the load
    effects at the output points; summary.json carries them with their method."""
    out = tmp_path / "c3"
    r = run("simulate", "--preset", "continuous-3", "--speed", "100", "--dt", "0.004",
            "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "support_1" in r.stdout and "kN m" in r.stdout and "mode-acceleration" in r.stdout
    points = json.loads((out / "summary.json").read_text())["points"]
    assert points["support_2"]["x_m"] == 70.0
    assert points["support_1"]["moment"]["static_min"] < 0          # hogging over the pier
    from vbi_cosim.core import beam
    from vbi_cosim.core.modal import modal_basis
    from vbi_cosim.core.modes_file import write_modes
    from vbi_cosim.core.params import Girder
    girder = Girder(spans=(30.0, 40.0, 30.0), flexural_rigidity=6.96e10,
                    mass_per_length=6818.5, elements=50, modes=10)
    basis = modal_basis(girder)
    write_modes(tmp_path / "modes.csv", beam.mesh(girder).nodes, basis.frequencies_hz, 0.05,
                basis.nodal[0::2], basis.nodal[1::2])
    (tmp_path / "imported.toml").write_text(
        '[bridge]\nspans = [30.0, 40.0, 30.0]\nmodes_file = "modes.csv"\n')
    out = tmp_path / "imported"
    r = run("simulate", "--preset", "continuous-3", "--config", "imported.toml", "--speed",
            "100", "--dt", "0.004", "--out", str(out), cwd=str(tmp_path))
    assert r.returncode == 0, r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert "imported modes" in summary["effects_method"]
    assert set(summary["points"]) == {"midspan_1", "midspan_2", "midspan_3"}
    assert "midspan_2" in r.stdout
    bad = tmp_path / "bad.toml"
    bad.write_text('[bridge]\nspans = [30.0, 40.0, 30.0]\nmodes_file = "nothere.csv"\n')
    r = run("simulate", "--preset", "continuous-3", "--config", str(bad), "--out",
            str(tmp_path / "x"))
    assert r.returncode == 2 and "nothere.csv" in r.stderr and "Traceback" not in r.stderr


def test_simulate_several_vehicles_names_each_and_writes_them(tmp_path):
    """A [[vehicles]] config: the printed header names every vehicle with its
    direction, lane and speed, and summary.json lists them with their wheels."""
    config = tmp_path / "meet.toml"
    config.write_text('[run]\ntime_step = 0.004\n[[vehicles]]\npreset = "hs20-44"\n'
                      '[[vehicles]]\npreset = "h20-44"\ndirection = -1\nlane = 1\n'
                      'speed_kmh = 60\n')
    out = tmp_path / "out"
    r = run("simulate", "--config", str(config), "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert ("2 vehicles (hs20-44 +x lane 0 80 km/h; h20-44 -x lane 1 60 km/h), road"
            in r.stdout.splitlines()[0])
    vehicles = json.loads((out / "summary.json").read_text())["vehicles"]
    assert [(v["name"], v["direction"], v["lane"]) for v in vehicles] == \
        [("hs20-44", 1, 0), ("h20-44", -1, 1)]
    assert vehicles[1]["wheel_names"] == ["v2_front", "v2_rear"]
    assert abs(vehicles[1]["speed"] - 60 / 3.6) < 1e-12
