"""A measured profile far outside ISO 8608 (elevations written in mm, read in m) is
warned of, naming the unit the file is read in; an ISO profile is not."""
from dataclasses import replace

import numpy as np
import pytest

from vbi_cosim.config import ISO_GD_MAX, profile_roughness
from vbi_cosim.core.presets import teesta
from vbi_cosim.core.road import gd_n0, random_profile


def iso_samples(road_class: str, seed: int = 3, spacing: float = 0.02):
    """An ISO 8608 profile synthesised over the whole band up to the Nyquist
    frequency of its samples (the roughness estimate's assumption)."""
    road = replace(teesta().road, road_class=road_class, seed=seed, wavenumber_min=1 / 300,
                   wavenumber_max=0.48 / spacing, sample_spacing=spacing)
    p = random_profile(road)
    return p.x, p.elevation_samples


@pytest.mark.parametrize("road_class", ["A", "C", "E", "H"])
def test_the_roughness_estimate_finds_the_iso_class(road_class):
    """Gd(n0) from the slopes, against the class's own Gd(n0) (ISO 8608's geometric
    mean): within a factor 1.3 (one realisation; the band stops a little short of
    Nyquist)."""
    x, r = iso_samples(road_class)
    assert 1 / 1.3 < profile_roughness(x, r) / gd_n0(road_class) < 1.3


def write(path, x, r):
    np.savetxt(path, np.column_stack([x, r]), delimiter=",", header="x_m,elevation",
               comments="")


def test_a_profile_in_mm_warns_and_names_the_unit(tmp_path, capsys):
    from vbi_cosim.cli.main import main
    x, r = iso_samples("A")
    x = x - 100.0
    write(tmp_path / "m.csv", x, r)
    write(tmp_path / "mm.csv", x, 1000.0 * r)
    assert profile_roughness(x, 1000.0 * r) > 10 * ISO_GD_MAX
    args = ["simulate", "--dt", "0.01", "--modes", "3"]
    for name, warned in (("m.csv", False), ("mm.csv", True)):
        (tmp_path / "c.toml").write_text(f'[road]\nprofile = "{name}"\n')
        assert main(args + ["--config", str(tmp_path / "c.toml"),
                            "--out", str(tmp_path / name[:-4])]) == 0
        err = capsys.readouterr().err
        assert ("warning" in err) == warned, err
    assert "ISO 8608" in err and "elevation [m]" in err and "mm" in err
