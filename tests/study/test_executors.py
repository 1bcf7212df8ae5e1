"""Executors give identical numbers; an interrupted study resumes without
recomputing a finished scenario; no file is half-written."""
from __future__ import annotations

import os

import pytest

from vbi_cosim.study import executors
from vbi_cosim.study.scenarios import study_cases

from .conftest import load

TINY = dict(speeds_kmh=[80], classes=["A-B", "C-D"], realisations=2, paper_variant=False,
            cosim=False)


def numbers(results):
    return {k: [(rec["seed"], rec["im"], rec["force_increase"]) for rec in r["records"]]
            for k, r in results.items()}


@pytest.fixture
def cases(write_config):
    base, settings = load(write_config(**TINY))
    return study_cases(base, settings)


def test_same_numbers_every_executor(cases, tmp_path):
    one = executors.execute(cases, str(tmp_path / "one"), workers=1, progress=False)
    procs = executors.execute(cases, str(tmp_path / "procs"), workers=2, progress=False)
    pytest.importorskip("dask.distributed")
    dask = executors.execute(cases, str(tmp_path / "dask"), workers=2, scheduler="local",
                             progress=False)
    assert numbers(one) == numbers(procs) == numbers(dask)       # bit for bit
    assert list(one) == [c.key for c in cases]


def test_worker_count_does_not_change_seeds(write_config):
    base, settings = load(write_config(**TINY))
    a = study_cases(base, settings)
    b = study_cases(base, settings)
    assert [c.seeds for c in a] == [c.seeds for c in b]
    assert [c.config_hash() for c in a] == [c.config_hash() for c in b]
    assert len(set(a[0].seeds)) == len(a[0].seeds)


def test_resume_recomputes_nothing_finished(cases, tmp_path, monkeypatch):
    out = str(tmp_path / "out")
    calls = []
    real = executors.run_case

    def interrupted(case, points=1500, **kw):
        if len(calls) == 2:
            raise KeyboardInterrupt
        calls.append(case.key)
        return real(case, points, **kw)

    monkeypatch.setattr(executors, "run_case", interrupted)
    with pytest.raises(KeyboardInterrupt):
        executors.execute(cases, out, workers=1, progress=False)
    cache = os.path.join(out, "cache")
    stored = sorted(os.listdir(cache))
    assert len(stored) == 2 and not [f for f in stored if not f.endswith(".json")]
    mtimes = {f: os.stat(os.path.join(cache, f)).st_mtime_ns for f in stored}

    finished = list(calls)
    calls.clear()
    monkeypatch.setattr(executors, "run_case",
                        lambda case, points=1500, **kw: (calls.append(case.key),
                                                         real(case, points, **kw))[1])
    results = executors.execute(cases, out, resume=True, workers=1, progress=False)
    assert not set(calls) & set(finished)
    assert len(calls) == len(cases) - 2
    assert set(results) == {c.key for c in cases}
    for f, t in mtimes.items():
        assert os.stat(os.path.join(cache, f)).st_mtime_ns == t
    # without --resume everything is recomputed
    calls.clear()
    executors.execute(cases, out, workers=1, progress=False)
    assert len(calls) == len(cases)


def test_a_corrupt_cache_entry_is_recomputed(cases, tmp_path):
    out = str(tmp_path / "out")
    executors.execute(cases[:1], out, workers=1, progress=False)
    path = executors.cache_path(out, cases[0])
    with open(path, "w") as f:
        f.write("{ truncated")
    assert executors.load_cached(out, cases[0]) is None
    executors.execute(cases[:1], out, resume=True, workers=1, progress=False)
    assert executors.load_cached(out, cases[0]) is not None


def test_cli_resume(write_config, tmp_path, capsys):
    from vbi_cosim.cli.main import main
    cfg = write_config(**TINY)
    out = str(tmp_path / "cli")
    assert main(["study", "--config", cfg, "--out", out, "--workers", "1", "--quiet"]) == 0
    before = {f: os.stat(os.path.join(out, "cache", f)).st_mtime_ns
              for f in os.listdir(os.path.join(out, "cache"))}
    assert main(["study", "--config", cfg, "--out", out, "--workers", "1", "--quiet",
                 "--resume"]) == 0
    after = {f: os.stat(os.path.join(out, "cache", f)).st_mtime_ns
             for f in os.listdir(os.path.join(out, "cache"))}
    assert before == after
    assert "resumed from the cache" in open(os.path.join(out, "report.md")).read()


def test_batched_and_one_at_a_time_agree(cases, tmp_path, monkeypatch):
    from vbi_cosim.study import runner
    rough = [c for c in cases if c.kind == "rough"][:1]
    a = executors.execute(rough, str(tmp_path / "a"), workers=1, progress=False)
    monkeypatch.setattr(runner, "USE_BATCHED", False)
    b = executors.execute(rough, str(tmp_path / "b"), workers=1, progress=False)
    for key in a:
        for ra, rb in zip(a[key]["records"], b[key]["records"]):
            assert ra["seed"] == rb["seed"]
            for k in ra["im"]:
                assert ra["im"][k] == pytest.approx(rb["im"][k], rel=1e-9, abs=1e-12)
            for k in ra["force_increase"]:
                assert ra["force_increase"][k] == pytest.approx(rb["force_increase"][k],
                                                                rel=1e-9)


def test_tasks_group_one_speed_and_change_no_number(write_config, tmp_path):
    """Rough classes and the smooth deck of one variant and speed form one task (the
    operators are built once); the numbers equal those of each case run alone."""
    base, settings = load(write_config(speeds_kmh=[60, 80], classes=["A-B", "C-D"],
                                       realisations=2, paper_variant=False, cosim=True))
    cases = study_cases(base, settings)
    tasks = executors.tasks_of(cases)
    assert tasks[0][0].kind == "cosim" and len(tasks[0]) == 1
    groups = {tuple(c.key for c in t) for t in tasks}
    assert ("default/rough/A-B/80kmh", "default/rough/C-D/80kmh",
            "default/smooth/none/80kmh") in groups
    assert ("default/rough/A-B/60kmh", "default/smooth/none/60kmh") in groups
    assert sorted(c.key for t in tasks for c in t) == sorted(c.key for c in cases)
    mono = [c for c in cases if c.kind != "cosim"]
    grouped = executors.execute(mono, str(tmp_path / "g"), workers=2, progress=False)
    alone = {c.key: executors.run_case(c) for c in mono}
    assert numbers(grouped) == numbers(alone)                    # bit for bit
    for k in grouped:
        assert grouped[k]["series"] == alone[k]["series"]


def test_records_from_maxima_equal_records_of_results(cases):
    from vbi_cosim.montecarlo import seeds as batched
    from vbi_cosim.core.crossing import crossing
    from vbi_cosim.core.modal import modal_basis
    from vbi_cosim.core.monolithic import static_crossing
    from vbi_cosim.study import runner
    case = [c for c in cases if c.kind == "rough"][0]
    first = case.realisation(0)
    basis = modal_basis(first.bridge)
    static = static_crossing(crossing(first, basis=basis))
    results = batched.simulate_seeds(first, case.seeds, output="series", basis=basis)
    maxima = batched.simulate_seeds(first, case.seeds, output="maxima", basis=basis)
    assert runner.records_from_maxima(maxima, static) == [runner.record(r, static)
                                                           for r in results]


def test_when_done_fires_once_its_cases_are_done(cases, tmp_path):
    """``when_done`` fires once its cases are done, with the results so far."""
    seen = []
    keys = [c.key for c in cases[:2]]
    executors.execute(cases, str(tmp_path / "h"), workers=1, progress=False,
                      when_done=[(keys, lambda done: seen.append(sorted(done)))])
    assert len(seen) == 1 and set(keys) <= set(seen[0])


def test_an_edited_profile_file_changes_the_cache_key(tmp_path):
    """The cache key covers the bytes of a file the scenario reads, not only its
    path: an edited measured profile must not reuse the cached result."""
    from dataclasses import replace

    from vbi_cosim.core.presets import teesta
    from vbi_cosim.study.scenarios import Case

    profile = tmp_path / "road.csv"
    profile.write_text("x,elevation\n-60,0\n120,0.001\n")
    base = teesta()
    scenario = replace(base, road=replace(base.road, profile=str(profile)))
    case = Case(variant="default", kind="smooth", road_class="none", speed_kmh=80.0,
                scenario=scenario, seeds=(0,))
    before = case.config_hash()
    assert case.config_hash() == before
    profile.write_text("x,elevation\n-60,0\n120,0.002\n")
    assert case.config_hash() != before
