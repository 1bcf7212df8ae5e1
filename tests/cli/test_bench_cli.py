"""``vbi-cosim bench`` is wired in; its helpers report, they never assert a speed."""
from __future__ import annotations

import io

import pytest

from vbi_cosim import bench
from vbi_cosim.cli.main import build_parser, main


def test_bench_subcommand_parses():
    args = build_parser().parse_args(["bench", "--quick", "--only", "1,2"])
    assert args.quick and args.only == "1,2" and callable(args.func)


def test_bench_rejects_unknown_section(capsys):
    assert main(["bench", "--only", "7"]) == 2
    assert "section 7" in capsys.readouterr().err


def test_measure_and_header():
    t = bench.measure(lambda: None, 3)
    assert t.repeat == 3 and t.wall >= 0.0 and t.cpu >= 0.0
    head = "\n".join(bench.header())
    assert "CPUs" in head and "numpy" in head


def test_cosim_section_reports_instead_of_failing():
    out = io.StringIO()
    bench.report(quick=True, sections=(), out=out)
    assert "vbi-cosim bench" in out.getvalue()


def test_study_section_runs_the_cli_as_a_subprocess(tmp_path):
    import sys
    cmd = bench.study_command(str(tmp_path / "o"), "--no-cosim")
    assert cmd[:3] == [sys.executable, "-m", "vbi_cosim.cli.main"]
    assert cmd[3:] == ["study", "--out", str(tmp_path / "o"), "--quiet", "--no-cosim"]
    dirs = iter(str(tmp_path / f"d{i}") for i in range(3))
    t = bench.run_command(lambda d: [sys.executable, "-c", "pass"], 3, lambda: next(dirs))
    assert t.repeat == 3 and t.wall > 0.0 and t.cpu >= 0.0
    with pytest.raises(RuntimeError, match="exit status 3: boom"):
        bench.run_command(lambda d: [sys.executable, "-c",
                                     "import sys; sys.stderr.write('boom'); sys.exit(3)"],
                          1, lambda: str(tmp_path / "x"))
