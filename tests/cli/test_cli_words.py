"""What the command line prints names what the user wrote (a flag, a config
section and key), stores what the user gave, and labels each number."""
import json

import pytest

from vbi_cosim.cli.main import main
from vbi_cosim.core.presets import PRESETS

COARSE = ["--dt", "0.01", "--modes", "3"]


def cli(capsys, *args):
    try:
        rc = main(list(args))
    except SystemExit as exc:
        rc = exc.code
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_a_bad_road_flag_is_named_as_written(tmp_path, capsys):
    rc, _, err = cli(capsys, "simulate", "--road", "q", "--out", str(tmp_path / "o"))
    assert rc == 2
    assert err.startswith("vbi-cosim simulate: error: --road 'q': unknown class"), err
    assert "Road.road_class" not in err


def test_a_lower_case_road_class_is_the_class(tmp_path, capsys):
    rc, out, err = cli(capsys, "simulate", "--road", "b", "--speed", "60", *COARSE,
                       "--out", str(tmp_path / "o"))
    assert rc == 0, err
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["road_class"] == "B"
    path = tmp_path / "c.toml"
    path.write_text('[road]\nclass = "c-d"\n')
    rc, out, err = cli(capsys, "config", "--config", str(path))
    assert rc == 0 and 'class = "C-D"' in out, err


@pytest.mark.parametrize("text,named,internal", [
    ("[bridge]\ndamping_ratio = 3\n", "[bridge] damping_ratio = 3", "Bridge."),
    ("[road]\nclass = 'Q'\n", "[road] class = 'Q'", "Road."),
    ("[bridge]\nspan = 50.0\nspans = [25.0, 20.0]\n", "[bridge] span = 50", "Bridge."),
])
def test_a_bad_config_value_is_named_by_its_section_and_key(tmp_path, capsys, text,
                                                              named, internal):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    rc, _, err = cli(capsys, "simulate", "--config", str(path), "--out", str(tmp_path / "o"))
    assert rc == 2 and named in err and internal not in err, err
    assert "None" not in err                  # TOML has no None to give


def test_an_invalid_float_names_the_subcommand(tmp_path, capsys):
    rc, _, err = cli(capsys, "simulate", "--speed", "abc")
    assert rc == 2 and err.startswith("vbi-cosim simulate: error: argument --speed"), err


def test_summary_stores_the_speed_as_given(tmp_path, capsys):
    rc, _, err = cli(capsys, "simulate", "--speed", "60", *COARSE, "--out", str(tmp_path / "o"))
    assert rc == 0, err
    text = (tmp_path / "o" / "summary.json").read_text()
    assert '"speed_kmh": 60.0,' in text           # not 60.00000000000001


def test_moving_forces_are_not_refused_for_a_dense_cost_they_do_not_have(tmp_path, capsys):
    """318 modes on a 200-element deck: the coupled system (322 DOFs) is refused for
    its dense cost; the moving forces solve 318 independent modal equations."""
    from dataclasses import replace

    from vbi_cosim.core.presets import teesta
    s = teesta()
    bridge = replace(s.bridge, elements=200, modes=318)
    with pytest.raises(ValueError, match="dense 322-DOF coupled system"):
        replace(s, bridge=bridge)
    moving = replace(s, bridge=bridge, run=replace(s.run, vbi=False))
    assert moving.bridge.modes == 318


def test_the_modal_sum_and_the_corrected_points_are_labelled(tmp_path, capsys):
    rc, out, err = cli(capsys, "simulate", "--preset", "continuous-3", "--modes", "10",
                       "--dt", "0.005", "--out", str(tmp_path / "o"))
    assert rc == 0, err
    lines = out.splitlines()
    head = next(i for i, x in enumerate(lines) if x.startswith("modal sum (10 modes)"))
    assert lines[head + 1].startswith("midspan deflection")
    assert any(x.startswith("load effects, corrected") for x in lines)


def test_help_names_the_fmu_cache_the_config_default_and_the_presets(capsys):
    from vbi_cosim.cli.main import build_parser
    sub = next(a for a in build_parser()._actions if a.dest == "command").choices
    fmu = next(a for a in sub["simulate"]._actions if a.dest == "fmu_dir")
    assert "fmus/build" not in fmu.help and "cache" in fmu.help
    for command in ("simulate", "config", "study"):
        actions = {a.dest: a for a in sub[command]._actions}
        assert "default: teesta" not in actions["config"].help
        for name in PRESETS:
            assert name in actions["preset"].help, (command, name)


def test_config_shows_the_girder_keys_a_simple_span_leaves_out(capsys):
    rc, out, _ = cli(capsys, "config")
    assert rc == 0
    bridge = out[out.index("[bridge]"):out.index("[vehicle]")]
    for key in ("spans", "segments", "end_supports", "modes_file"):
        assert f"# {key} = " in bridge, key


def test_config_tables_prints_a_preset_vehicle_to_edit(tmp_path, capsys):
    from vbi_cosim.config import load_config
    from vbi_cosim.core.presets import teesta, vehicle_preset
    rc, out, err = cli(capsys, "config", "--vehicle", "eu-5-axle", "--tables")
    assert rc == 0, err
    assert 'preset = "eu-5-axle"' not in out and "[[vehicle.bodies.axles]]" in out
    path = tmp_path / "truck.toml"
    path.write_text(out)
    assert load_config(str(path), teesta()).vehicle == vehicle_preset("eu-5-axle")
