"""Before a long run: an estimate, a refusal of an absurd request, progress by
crossing, and the FMU build's message printed above the progress bar."""
from __future__ import annotations

import os
from dataclasses import replace

import pytest

from vbi_cosim.core.crossing import step_count
from vbi_cosim.study import estimate as est
from vbi_cosim.study.scenarios import study_cases

from .conftest import load


def test_crossings_counted_by_hand(write_config):
    base, settings = load(write_config(speeds_kmh=[60, 80], classes=["A-B", "C-D"],
                                       realisations=7, cosim=True, paper_variant=False))
    cases = study_cases(base, settings)
    # rough: A-B at 60, 80 and C-D at 80 (7 each); smooth at 60, 80; moving loads; cosim
    assert est.estimate(cases, 2).crossings == 3 * 7 + 2 + 1 + 1
    probe = study_cases(base, replace(settings, realisations=1))
    assert est.estimate(probe, 2, realisations=7).crossings == 3 * 7 + 2 + 1 + 1


def test_time_and_memory_scale_with_the_realisations(write_config):
    base, settings = load(write_config(speeds_kmh=[80], classes=["A-B"], realisations=1,
                                       cosim=False, paper_variant=False))
    cases = study_cases(base, settings)
    small, large = est.estimate(cases, 1, 10), est.estimate(cases, 1, 10_000)
    assert large.seconds > small.seconds and large.peak_bytes > 100 * small.peak_bytes
    rough = [c for c in cases if c.kind == "rough"][0]
    s = rough.scenario
    # per realisation: the sampled profile and the road under 2 wheels at every step
    per_run = 8.0 * (1 / (s.road.wavenumber_min * s.road.sample_spacing) + 4 * step_count(s))
    # and, once, the composed step operators: p steps of (p n_out + m) x (m + 1 +
    # (p + 1) n_in) with m = 2 (4 + 3 modes), n_out = midspan + 2 x 2 wheels + the
    # simple span's 4 load effects, one input per wheel
    p, m, n_out, n_in = est.march_sizes(s)["p"], 14, 9, 2
    operators = 8.0 * step_count(s) * (p * n_out + m) * (m + 1 + (p + 1) * n_in) / p
    assert est.case_bytes(rough, 1000) == pytest.approx(1000 * per_run + operators)


def test_absurd_request_refused_in_one_line_naming_the_estimate(tmp_path, capsys):
    from vbi_cosim.cli.main import main
    out = tmp_path / "o"
    assert main(["study", "--realisations", "100000000", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "GB of memory" in err[0] and "100000000" not in err[0]
    assert "crossings" in err[0] and "--realisations" in err[0]
    assert not out.exists()


def test_check_feasible_against_a_given_memory():
    e = est.Estimate(crossings=10, seconds=5.0, peak_bytes=3e9, workers=2)
    est.check_feasible(e, memory=4e9)
    with pytest.raises(ValueError, match="this machine has 2 GB"):
        est.check_feasible(e, memory=2e9)
    with pytest.raises(ValueError, match="more than a week"):
        est.check_feasible(est.Estimate(10, 8 * 86400.0, 1.0, 2), memory=4e9)


def test_progress_counts_crossings_and_prints_messages_above(write_config, tmp_path,
                                                            monkeypatch, capsys):
    from vbi_cosim.study import executors
    base, settings = load(write_config(speeds_kmh=[80], classes=["A-B"], realisations=3,
                                       cosim=False, paper_variant=False))
    cases = study_cases(base, settings)
    real = executors.run_case

    def noisy(case, points=1500, **kw):
        r = real(case, points, **kw)
        r["messages"] = [f"built something for {case.key}"]
        return r

    monkeypatch.setattr(executors, "run_case", noisy)
    out = str(tmp_path / "out")
    executors.execute(cases, out, workers=1, progress=True)
    err = capsys.readouterr().err
    assert f"/{3 + 1 + 1}" in err and "crossing" in err          # 3 rough, smooth, moving
    assert "built something for" in err
    for f in os.listdir(os.path.join(out, "cache")):
        assert "built something" not in open(os.path.join(out, "cache", f)).read()
