"""Output files get the mode the umask allows, as ``open(path, "w")`` would give
them (not the 0600 of the atomic writer's temporary file)."""
import os
import stat

import numpy as np
import pytest

from vbi_cosim import io
from vbi_cosim.core.results import Result


@pytest.fixture
def umask():
    """Set the process umask for a test and restore it after."""
    old = os.umask(0o022)
    os.umask(old)
    yield lambda mask: os.umask(mask)
    os.umask(old)


def mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.mark.parametrize("mask", [0o022, 0o027, 0o077])
def test_every_writer_creates_its_file_as_the_umask_allows(tmp_path, umask, mask):
    umask(mask)
    plain = tmp_path / "plain.txt"
    with open(plain, "w") as f:                 # the independent truth: open() itself
        f.write("x")
    expected = 0o666 & ~mask
    assert mode(plain) == expected
    io.write_text(str(tmp_path / "a.txt"), "text")
    io.write_json(str(tmp_path / "a.json"), {"a": 1})
    io.write_csv(str(tmp_path / "a.csv"), ["x"], np.zeros((2, 1)))
    t = np.linspace(0.0, 1.0, 3)
    io.write_outputs(str(tmp_path / "run"), Result(t, {"midspan_displacement": t},
                                                   {"midspan_displacement": "m"}), {"a": 1})
    for name in ("a.txt", "a.json", "a.csv", "run/timeseries.csv", "run/summary.json"):
        assert mode(tmp_path / name) == expected, name


def test_current_umask_reads_without_changing_it(umask):
    umask(0o027)
    assert io.current_umask() == 0o027
    assert io.current_umask() == 0o027
