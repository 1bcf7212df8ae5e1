"""Every ``python`` block of the README and of docs/*.md runs as written (the docs
cannot rot): the README's one script, the master's scripts (docs/master.md), the
tutorial's. Each runs in a fresh interpreter in an empty folder."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCUMENTS = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))


def scripts(path: Path) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", path.read_text(encoding="utf-8"),
                      flags=re.S | re.M)


SCRIPTS = [(path, i, code) for path in DOCUMENTS for i, code in enumerate(scripts(path))]


def test_the_readme_has_one_script_and_the_master_doc_two():
    assert len(scripts(ROOT / "README.md")) == 1
    assert len(scripts(ROOT / "docs" / "master.md")) == 2


@pytest.mark.parametrize("path,index,code", SCRIPTS,
                         ids=[f"{p.relative_to(ROOT).as_posix()}:{i}" for p, i, _ in SCRIPTS])
def test_doc_script_runs(path, index, code, tmp_path):
    if 'load_ssp("system.ssp")' in code:                   # the SSP the script loads
        done = subprocess.run([sys.executable, "-m", "vbi_cosim.cli.main", "export-ssp",
                               "--out", str(tmp_path / "system.ssp")],
                              capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    if "for coupling in" in code:                          # the README's comparison
        assert re.search(r"iterative\s+max error of the midspan deflection \d\.\de-(09|1\d)",
                         done.stdout), done.stdout
        return
    assert "True" in done.stdout, done.stdout
    if "ensure_fmus" in code:
        assert "['bridge', 'vehicle']" in done.stdout and "completed" in done.stdout
    if "load_ssp" in code:
        assert (tmp_path / "ssp-timeseries.csv").stat().st_size > 1000


def test_the_truck_example_of_the_tutorial_runs(tmp_path):
    """docs/examples/truck_im_table.py, as docs/tutorial.md runs it, on one truck,
    one road class and one realisation."""
    done = subprocess.run([sys.executable, str(ROOT / "docs" / "examples" / "truck_im_table.py"),
                           "--realisations", "1", "--vehicles", "eu-5-axle", "--classes", "A-B"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    rows = re.findall(r"^\| eu-5-axle \| A-B \| (\d+) \|", done.stdout, flags=re.M)
    assert len(rows) == 4, done.stdout
