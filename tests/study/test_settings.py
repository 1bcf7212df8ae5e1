"""The study file, the CLI's errors, the cross-check path and the import rule."""
from __future__ import annotations

import subprocess
import sys

import pytest

from vbi_cosim.study import StudySettings
from vbi_cosim.core.road import realisation_seed
from vbi_cosim.study.scenarios import study_cases, variant_scenario

from .conftest import load


def test_defaults_and_file(write_config):
    base, settings = load(write_config(realisations=4, speeds_kmh=[50]))
    assert settings.realisations == 4 and settings.speeds_kmh == (50.0,)
    assert base.bridge.modes == 3 and base.run.time_step == 0.005
    default = StudySettings()
    assert default.speeds_kmh == (40.0, 60.0, 80.0, 100.0)
    assert default.classes == ("A-B", "B-C", "C-D", "D-E")


def test_bad_study_key_names_it(write_config):
    with pytest.raises(ValueError, match="realizations"):
        load(write_config(realizations=3))
    with pytest.raises(ValueError, match="road class"):
        load(write_config(classes=["Z"]))


def test_cli_error_is_one_line(write_config, capsys):
    from vbi_cosim.cli.main import main
    assert main(["study", "--config", write_config(realisations=0)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "realisations" in err[0]
    assert main(["study", "--config", "/nonexistent.toml"]) == 2


def test_paper_variant_choices(write_config):
    base, settings = load(write_config())
    p = variant_scenario(base, "paper", settings)
    assert p.run.static_loads == "sprung-only" and p.bridge.modes == 2
    assert p.road.wavenumber_min == pytest.approx(1 / settings.paper_profile_length)
    assert p.road.wavenumber_max == pytest.approx(1 / settings.paper_sampling_interval)


def test_scenario_set(write_config):
    base, settings = load(write_config(cosim=True))
    keys = [c.key for c in study_cases(base, settings)]
    assert len(keys) == len(set(keys))
    for v in (40, 60, 80, 100):
        assert f"default/rough/A-B/{v}kmh" in keys and f"default/smooth/none/{v}kmh" in keys
    for c in ("B-C", "C-D", "D-E"):
        assert f"default/rough/{c}/80kmh" in keys and f"paper/rough/{c}/80kmh" in keys
    assert "default/moving-loads/none/80kmh" in keys and "default/cosim/A-B/80kmh" in keys
    assert realisation_seed(2021, 0) != realisation_seed(2021, 1)
    assert realisation_seed(2021, 0) == realisation_seed(2021, 0)


def _fake_cosim(fail):
    def solver(scenario, **options):
        if fail:
            raise RuntimeError("FMU build failed")
        from vbi_cosim.core.monolithic import simulate
        r = simulate(scenario)
        r.info["coupling"] = options["coupling"]
        return r
    return solver


@pytest.mark.parametrize("fail", [False, True])
def test_cosim_cross_check(write_config, tmp_path, monkeypatch, fail):
    from vbi_cosim import solvers
    from vbi_cosim.study import run_study
    monkeypatch.setattr(solvers, "available",
                        lambda: {"monolithic": None, "cosim": _fake_cosim(fail)})
    base, settings = load(write_config(speeds_kmh=[80], classes=["A-B"], realisations=1,
                                       paper_variant=False, cosim=True))
    out = run_study(base, settings, str(tmp_path), workers=1, progress=False)
    report = open(out["report"]).read()
    r = [v for v in out["results"].values() if v["kind"] == "cosim"][0]
    if fail:
        assert r["status"] == "unavailable" and "FMU build failed" in report
        assert not any(v["kind"] == "cosim" for v in _cached(tmp_path))
    else:
        assert r["status"] == "ok"
        assert r["cosim"]["im"] == r["monolithic"]["im"]
        assert "gauss-seidel" in report


def _cached(folder):
    import json
    import os
    cache = os.path.join(folder, "cache")
    return [json.load(open(os.path.join(cache, f))) for f in os.listdir(cache)]


def test_study_imports_no_fmi_or_master():
    code = ("import sys, vbi_cosim.study, vbi_cosim.study.plots, vbi_cosim.cli.study_cmd; "
            "bad = [m for m in sys.modules if m.split('.')[0] in "
            "('fmpy', 'pythonfmu', 'master', 'fmus')]; print(bad); assert not bad")
    subprocess.run([sys.executable, "-c", code], check=True)
