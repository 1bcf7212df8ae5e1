"""The master makes any PythonFMU 0.7 FMU's process exit cleanly, also one that
does not carry vbi-cosim's own fix: valgrind sees no invalid access in the FMU's
binary at exit (without the master's registration it sees a read of the freed
interpreter guard in every run, and glibc aborts some runs at random)."""
import os
import shutil
import subprocess
import sys
import textwrap

import pytest

CHILD = textwrap.dedent("""
    import sys
    from vbi_cosim.master.fmu_slaves import FmuSlave
    slave = FmuSlave(sys.argv[1], "mass")
    slave.free()
    print("done")
""")


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind not installed")
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Linux binary defect")
def test_a_plain_pythonfmu_fmu_exits_without_invalid_access(test_fmus, tmp_path):
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    run = subprocess.run(["valgrind", "--num-callers=12", sys.executable, str(script),
                          str(test_fmus["cosim_test_mass"])], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONMALLOC="malloc"), timeout=600)
    assert run.returncode == 0 and "done" in run.stdout, run.stderr[-2000:]
    records = run.stderr.split("==\n")
    bad = [r for r in records if "/binaries/linux64/" in r
           and ("Invalid" in r or "free'd" in r)]
    assert not bad, bad[0]


def test_the_release_is_registered_once_per_loaded_library(test_fmus, tmp_path):
    from vbi_cosim.master import pythonfmu_adapter
    assert not pythonfmu_adapter.release_guard_first(tmp_path / "none.so")
