"""Vehicle presets and tyre contact from the command line (in-process, fast
settings): every preset runs, `config --vehicle` prints a file that loads back to
the same scenario, unknown names exit 2 with one line, the half-car preset is the
default vehicle, and unilateral tyres equal linear ones while no wheel lifts off."""
import json
from dataclasses import replace

import numpy as np
import pytest

from vbi_cosim.cli.main import main
from vbi_cosim.config import load_config
from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.monolithic import integrate_vbi
from vbi_cosim.core.params import Road, Run
from vbi_cosim.core.presets import VEHICLE_PRESETS, teesta, vehicle_preset
from vbi_cosim.core.unilateral import integrate_vbi_unilateral

FAST = ["--dt", "0.002", "--modes", "4", "--speed", "100"]


def simulate(tmp_path, name, *args):
    out = tmp_path / name
    rc = main(["simulate", *FAST, "--out", str(out), *args])
    return rc, json.loads((out / "summary.json").read_text()) if rc == 0 else None


@pytest.mark.parametrize("name", list(VEHICLE_PRESETS))
def test_every_vehicle_preset_simulates(name, tmp_path, capsys):
    rc, summary = simulate(tmp_path, name, "--vehicle", name, "--road", "A-B")
    assert rc == 0
    printed = capsys.readouterr().out
    n = len(vehicle_preset(name).axles) if name != "h20-44" else 2
    axles = summary["axles"]
    assert len(axles) == n and summary["vehicle"] == name
    assert [a["name"] for a in axles] == (["front", "rear"] if n == 2 else
                                          [f"axle{i + 1}" for i in range(n)])
    assert axles[0]["offset_m"] == 0.0 and all(
        b["offset_m"] > a["offset_m"] for a, b in zip(axles, axles[1:]))
    # the axle loads carry the vehicle's weight
    total = sum(a["static_load_n"] for a in axles)
    v = vehicle_preset(name)
    planar = v.as_planar() if hasattr(v, "as_planar") else v
    weight = 9.81 * sum(b.mass + sum(x.mass for x in b.axles) for b in planar.bodies)
    assert total == pytest.approx(weight, rel=1e-12)
    assert summary["contact"] == "unilateral" and isinstance(summary["lift_offs"], int)
    for a in axles:                                           # one printed line per axle
        assert f"{a['name']} ({a['offset_m']:.2f}) force" in printed
    assert ("front_max_m" in summary["dynamic"]) == (n == 2)


def test_config_vehicle_prints_the_citation_and_loads_back(tmp_path, capsys):
    for name in VEHICLE_PRESETS:
        assert main(["config", "--vehicle", name]) == 0
        text = capsys.readouterr().out
        vehicle = text[text.index("[vehicle]"):text.index("[road]")]
        assert vehicle.splitlines()[1] == \
            f"# {name}: {VEHICLE_PRESETS[name].description}"
        assert VEHICLE_PRESETS[name].citation.split()[0] in vehicle
        path = tmp_path / f"{name}.toml"
        path.write_text(text)
        assert load_config(str(path)) == replace(teesta(), vehicle=vehicle_preset(name))


@pytest.mark.parametrize("command", [["simulate"], ["config"], ["study"]])
def test_an_unknown_vehicle_exits_2_with_one_line(command, tmp_path, capsys):
    rc = main(command + ["--vehicle", "tank", "--out", str(tmp_path / "o")]
              if command != ["config"] else command + ["--vehicle", "tank"])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "'tank'" in err and all(n in err for n in VEHICLE_PRESETS)
    assert not (tmp_path / "o").exists()


def test_bad_contact_exits_2_naming_the_choices(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--contact", "sticky"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "sticky" in err and "unilateral" in err


def test_the_half_car_preset_is_the_default_vehicle(tmp_path, capsys):
    rc1, default = simulate(tmp_path, "default", "--road", "C-D")
    rc2, named = simulate(tmp_path, "named", "--road", "C-D", "--vehicle", "h20-44")
    assert rc1 == rc2 == 0 and default == named


def test_unilateral_equals_linear_where_no_wheel_lifts_off(tmp_path, capsys):
    """CLI: on class A-B no contact force reaches zero, so both contacts give the
    same summary; core: the event-located integrator stepped from t = 0 (its own
    per-step solves) equals the linear batched march to round-off, for the
    5-axle truck."""
    rc1, lin = simulate(tmp_path, "lin", "--road", "A-B", "--contact", "linear")
    rc2, uni = simulate(tmp_path, "uni", "--road", "A-B", "--contact", "unilateral")
    assert rc1 == rc2 == 0 and uni["lift_offs"] == 0 and not lin["wheel_lift_off"]
    for key in ("impact_factor", "contact_force_increase"):
        for k, v in lin[key].items():
            assert uni[key][k] == pytest.approx(v, rel=1e-9, abs=1e-12)
    s = replace(teesta(), vehicle=vehicle_preset("eu-5-axle"),
                bridge=replace(teesta().bridge, modes=4),
                road=Road(road_class="A-B", seed=3, approach=10.0),
                run=Run(speed=25.0, time_step=2e-3))
    c = crossing(s)
    z, _, _ = integrate_vbi(c)
    h = integrate_vbi_unilateral(c)
    assert h.lift_offs == 0 and h.active.all()
    assert np.max(np.abs(h.z - z)) <= 1e-9 * np.max(np.abs(z))
