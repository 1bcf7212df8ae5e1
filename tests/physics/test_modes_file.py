"""Imported modes (``Bridge.modes_file``): the round trip of our own beam through
the file, the spline path without slopes, and the refusal of bad files."""
import math
from dataclasses import replace

import numpy as np
import pytest

from vbi_cosim.core import beam
from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.modal import modal_basis
from vbi_cosim.core.modes_file import read_modes, write_modes
from vbi_cosim.core.monolithic import simulate_vbi
from vbi_cosim.core.params import KMH, Bridge, Girder, Road, Run, Scenario
from vbi_cosim.core.presets import h20_44

EI, M = 2.0e10, 1.2e4


def continuous(**kw):
    return Girder(spans=(20.0, 26.0), flexural_rigidity=EI, mass_per_length=M,
                  elements=46, modes=8, **kw)


def write_beam(path, bridge, slopes=True, moments=None):
    basis = modal_basis(bridge)
    mesh = beam.mesh(bridge)
    write_modes(path, mesh.nodes, basis.frequencies_hz, bridge.damping_ratio,
                basis.nodal[0::2], basis.nodal[1::2] if slopes else None,
                moments=moments, comment="our beam, written by the test")
    return basis


def imported(bridge, path, **kw):
    return replace(bridge, modes_file=str(path), flexural_rigidity=None, **kw)


def test_round_trip_of_our_beam_gives_the_same_crossing(tmp_path):
    bridge = continuous()
    path = tmp_path / "modes.csv"
    basis = write_beam(path, bridge)
    other = imported(bridge, path)                 # keeps m: the normalisation is checked
    b2 = modal_basis(other)
    x = np.linspace(-1.0, 47.0, 977)
    np.testing.assert_allclose(b2.shapes(x), basis.shapes(x), rtol=0, atol=1e-13)
    np.testing.assert_allclose(b2.slopes(x), basis.slopes(x), rtol=0, atol=1e-13)
    scenario = Scenario(bridge=bridge, vehicle=h20_44(), road=Road("A-B", seed=3),
                        run=Run(speed=70 * KMH))
    r1 = simulate_vbi(crossing(scenario))
    r2 = simulate_vbi(crossing(replace(scenario, bridge=other)))
    for name in ("front_displacement", "rear_force", "y_s", "q"):
        scale = np.abs(r1[name]).max()
        np.testing.assert_allclose(r2[name], r1[name], rtol=0, atol=1e-10 * scale)


def test_spline_path_without_slopes_converges_to_the_beam(tmp_path):
    """No slope rows: the cubic spline (phi'' = 0 at the pinned ends) through the
    sampled shapes; its error falls as the samples densify (O(h^4) for values)."""
    bridge = Girder(spans=(20.0, 26.0), flexural_rigidity=EI, mass_per_length=M,
                    elements=184, modes=4)
    basis = modal_basis(bridge)
    x = np.linspace(0.0, 46.0, 2001)
    errors = []
    for step in (8, 4, 2):                          # 1, 0.5, 0.25 m spacing of samples
        nodes = beam.mesh(bridge).nodes[::step]
        write_modes(tmp_path / "s.csv", nodes, basis.frequencies_hz, 0.05,
                    basis.shapes(nodes))
        b2 = modal_basis(imported(bridge, tmp_path / "s.csv"))
        errors.append(np.abs(b2.shapes(x) - basis.shapes(x)).max() / np.abs(basis.shapes(x)).max())
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 1e-5 and np.all(rates > 3.0), (errors, rates)


def test_modal_masses_scale_the_shapes(tmp_path):
    bridge = continuous()
    basis = modal_basis(bridge)
    mesh = beam.mesh(bridge)
    scale = np.arange(1, 9) * 0.37               # shapes as an FE program may give them
    path = tmp_path / "m.csv"
    write_modes(path, mesh.nodes, basis.frequencies_hz, 0.05, basis.nodal[0::2] * scale,
                basis.nodal[1::2] * scale)
    text = path.read_text().splitlines()
    text.insert(3, "modal_mass_kg,,," + ",".join(repr(float(s * s)) for s in scale))
    path.write_text("\n".join(text) + "\n")
    b2 = modal_basis(imported(bridge, path))
    np.testing.assert_allclose(b2.nodal, basis.nodal, atol=1e-12 * np.abs(basis.nodal).max())


def test_moments_are_read(tmp_path):
    bridge = continuous()
    path = tmp_path / "mom.csv"
    write_beam(path, bridge, moments={"pier_1": (20.0, np.arange(8.0))})
    data = read_modes(str(path), imported(bridge, path))
    x, values = data.moments["pier_1"]
    assert x == 20.0 and np.array_equal(values, np.arange(8.0))


def edit(path, line_no, new):
    lines = path.read_text().splitlines()
    lines[line_no - 1] = new
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("change, message", [
    (lambda ls: ls.__setitem__(7, ls[7].replace(ls[7].split(",")[2], "0.1", 1)),
     "line 8: x = 0.1 m is not above the previous x = 2 m"),
    (lambda ls: ls.__setitem__(6, ",".join(ls[6].split(",")[:4] + ["nan"] + ls[6].split(",")[5:])),
     "line 7: shape: 'nan' (column 2) is not finite"),
    (lambda ls: ls.__setitem__(2, "frequency_hz,,," + ",".join(
        ["3.0", "2.0"] + ls[2].split(",")[5:])), "line 3: frequency of mode 2"),
    (lambda ls: ls.__setitem__(3, "damping_ratio,,," + ",".join(["1.5"] * 8)),
     "line 4: damping ratio of mode 1 = 1.5"),
    (lambda ls: ls.__setitem__(6, ls[6] + ",1.0"), "line 7: 12 fields, the header has 11"),
    (lambda ls: ls.__setitem__(1, "kind,x_m,mode_1"), "line 2: expected the header"),
    (lambda ls: ls.__setitem__(6, "shapes" + ls[6][5:]), "line 7: unknown kind 'shapes'"),
])
def test_bad_files_are_refused_naming_the_line(tmp_path, change, message):
    bridge = continuous()
    path = tmp_path / "bad.csv"
    write_beam(path, bridge)
    lines = path.read_text().splitlines()
    change(lines)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError) as info:
        modal_basis(imported(bridge, path))
    assert message in str(info.value) and "bad.csv" in str(info.value)


def test_a_mode_not_mass_normalised_is_refused(tmp_path):
    bridge = continuous()
    basis = modal_basis(bridge)
    mesh = beam.mesh(bridge)
    shapes = basis.nodal[0::2].copy()
    slopes = basis.nodal[1::2].copy()
    shapes[:, 2] *= 1.1
    slopes[:, 2] *= 1.1
    path = tmp_path / "n.csv"
    write_modes(path, mesh.nodes, basis.frequencies_hz, 0.05, shapes, slopes)
    with pytest.raises(ValueError, match=r"line 2: mode 3 is not mass-normalised: the "
                                         r"integral of m phi\^2 dx = 1\.21"):
        modal_basis(imported(bridge, path))


def test_the_file_must_span_the_deck_and_have_enough_modes(tmp_path):
    bridge = continuous()
    path = tmp_path / "d.csv"
    write_beam(path, bridge)
    with pytest.raises(ValueError, match="the deck 0 .. 50 m"):
        modal_basis(imported(replace(bridge, span=None, spans=(20.0, 30.0)), path))
    with pytest.raises(ValueError, match="8 modes, Bridge.modes = 9"):
        modal_basis(imported(bridge, path, modes=9))
    with pytest.raises(ValueError, match="cannot be read"):
        modal_basis(imported(bridge, tmp_path / "missing.csv"))


def test_docs_example_is_a_valid_file(tmp_path):
    """The worked example of docs/modes-file.md reads, and its numbers are those of
    the two-span girder it describes (lam L = pi, 3.9266 for 2 x 20 m)."""
    from pathlib import Path
    doc = (Path(__file__).parents[2] / "docs" / "modes-file.md").read_text()
    block = doc.split("```csv\n", 1)[1].split("```", 1)[0]
    path = tmp_path / "example.csv"
    path.write_text(block)
    b = Girder(spans=(20.0, 20.0), mass_per_length=1.0e4, modes_file=str(path), modes=2)
    basis = modal_basis(b)
    lam = np.array([math.pi, 3.92660231]) / 20.0
    np.testing.assert_allclose(basis.omega, lam**2 * math.sqrt(2.0e10 / 1.0e4), rtol=1e-4)


def test_load_effects_of_imported_modes_match_the_beam_plain_sums(tmp_path):
    """Our beam's modal moments written to the file: the imported path gives the
    beam path's plain modal sums of the midspan deflections and the pier moment."""
    from vbi_cosim.core.load_effects import effect_arrays, load_effects
    bridge = continuous()
    beam_effects = load_effects(bridge, modal_basis(bridge))
    moments = {name: (x, beam_effects.modal[beam_effects.keys.index((name, "moment"))])
               for name, x in (("support_1", 20.0), ("midspan_2", 33.0))}
    path = tmp_path / "mom.csv"
    write_beam(path, bridge, moments=moments)
    other = imported(bridge, path)
    scenario = Scenario(bridge=bridge, vehicle=h20_44(), road=Road("A-B", seed=4),
                        run=Run(speed=60 * KMH))
    r1 = simulate_vbi(crossing(scenario))
    c2 = crossing(replace(scenario, bridge=other))
    r2 = simulate_vbi(c2)
    imported_effects = load_effects(other, c2.basis)
    assert ("support_1", "moment") in imported_effects.keys
    assert ("support_0", "reaction") not in imported_effects.keys
    a = effect_arrays(beam_effects, r1, corrected=False)
    b = effect_arrays(imported_effects, r2, corrected=False)
    for key in ("midspan_1_deflection", "midspan_2_deflection", "support_1_moment",
                "midspan_2_moment"):
        np.testing.assert_allclose(b[key], a[key], rtol=0, atol=1e-10 * np.abs(a[key]).max())
    with pytest.raises(ValueError, match="no static flexibility"):
        effect_arrays(imported_effects, r2, corrected=True)
