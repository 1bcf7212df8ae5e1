"""`vbi-cosim modes-from-opensees`: the modes of an openseespy model through the
modes file, against our beam, the closed forms and the beam path's crossing.

The openseespy models are plane beams of elasticBeamColumn elements with
consistent mass (``-cMass``, the Hermite element's consistent mass, as our FE) on
the nodes of our mesh, axial DOF restrained (our beam has none): the same discrete
model, so OpenSees's modes differ from ours only by the round-off of two eigen
solvers. Its bound (derived here, not fitted): a backward-stable symmetric
eigensolver errs in lambda_n by about eps * lambda_max, so relatively by
eps * lambda_max / lambda_n; lambda_max is bounded by the largest eigenvalue of an
element (Irons-Treharne). Tests that need openseespy (Python >= 3.12) skip without
it; the missing-openseespy message is checked everywhere.
"""
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from vbi_cosim.core import beam
from vbi_cosim.cli.main import main
from vbi_cosim.core.modal import modal_basis
from vbi_cosim.core.monolithic import simulate
from vbi_cosim.opensees_modes import parse_deck_line, parse_node_tags
from vbi_cosim.core.params import KMH, Girder, Road, Run, Scenario
from vbi_cosim.core.presets import h20_44, teesta_bridge

EXAMPLE = Path(__file__).parents[2] / "docs" / "examples" / "opensees_teesta.py"
EPS = np.finfo(float).eps


def export(capsys, script, out, *options):
    code = main(["modes-from-opensees", str(script), "--out", str(out), *options])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def error_lines(err):
    return [line for line in err.splitlines() if ": error: " in line]


def test_without_openseespy_the_command_exits_2_naming_python_and_the_extra(
        tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "openseespy", None)     # import fails as if absent
    monkeypatch.setitem(sys.modules, "openseespy.opensees", None)
    out = tmp_path / "modes.csv"
    code, _, err = export(capsys, EXAMPLE, out, "--deck-line", "y=0")
    assert code == 2 and not out.exists()
    (line,) = error_lines(err)
    assert "openseespy is not installed" in line and "Python >= 3.12" in line \
        and "vbi-cosim[opensees]" in line


def test_an_unwritable_out_is_refused_before_any_work(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, _, err = export(capsys, EXAMPLE, blocker / "sub" / "modes.csv", "--deck-line", "y=0")
    (line,) = error_lines(err)
    assert code == 2 and "--out" in line and "cannot create or write this folder" in line
    code, _, err = export(capsys, EXAMPLE, tmp_path, "--deck-line", "y=0")
    assert code == 2 and "is a folder" in error_lines(err)[0]


def test_deck_options_are_parsed_or_refused_naming_the_value():
    assert parse_node_tags("1-3,7") == (1, 2, 3, 7)
    assert parse_deck_line("y=0,z=7.5") == {1: 0.0, 2: 7.5}
    with pytest.raises(ValueError, match=r"--deck-nodes '1-x': '1-x' is not a node tag"):
        parse_node_tags("1-x")
    with pytest.raises(ValueError, match=r"'w=1' is not AXIS=VALUE"):
        parse_deck_line("w=1")


# ---- with openseespy -----------------------------------------------------------

def beam_script(path, nodes, supports, flexural_rigidity, mass_per_length):
    """An openseespy plane beam on the given node positions (literals): pinned at
    the supports, consistent mass, axial DOF restrained."""
    lines = ["import openseespy.opensees as ops",
             "ops.wipe()",
             "ops.model('basic', '-ndm', 2, '-ndf', 3)",
             "ops.geomTransf('Linear', 1)"]
    for i, x in enumerate(nodes):
        lines.append(f"ops.node({i + 1}, {float(x)!r}, 0.0)")
        vertical = 1 if any(abs(x - s) < 1e-9 for s in supports) else 0
        lines.append(f"ops.fix({i + 1}, 1, {vertical}, 0)")
    for e in range(len(nodes) - 1):
        lines.append(f"ops.element('elasticBeamColumn', {e + 1}, {e + 1}, {e + 2}, 1.0, "
                     f"{flexural_rigidity!r}, 1.0, 1, '-mass', {mass_per_length!r}, '-cMass')")
    path.write_text("\n".join(lines) + "\n")
    return path


def roundoff_bound(bridge, basis):
    """(N,) relative round-off bound of lambda_n: 10 eps lambda_max / lambda_n, with
    lambda_max bounded by the largest element eigenvalue (free element)."""
    mesh = beam.mesh(bridge)
    element_max = max(scipy.linalg.eigh(*beam.element_matrices(ei, m, le), eigvals_only=True)[-1]
                      for ei, m, le in zip(mesh.flexural_rigidity, mesh.mass_per_length,
                                           mesh.lengths))
    return 10.0 * EPS * element_max / basis.omega**2


def check_moments(bridge, path, ours, tol):
    """The file's modal moments against our beam's (load_effects: element end
    forces), sign-aligned by the shapes, to the round-off bound tol times the
    moment scale of mode n, EI k_n^2 sqrt(2 / (m L)) (k_n^4 = m omega_n^2 / EI)."""
    from vbi_cosim.core.load_effects import load_effects
    from vbi_cosim.core.modes_file import read_modes
    data = read_modes(str(path), imported(bridge, path))
    effects = load_effects(bridge, ours)
    sign = np.sign(np.sum(data.shapes[:, :ours.n_modes] * ours.nodal[0::2], axis=0))
    m, ei = bridge.mass_per_length, bridge.flexural_rigidity
    scale = ei * np.sqrt(m * ours.omega**2 / ei) * np.sqrt(2.0 / (m * bridge.span))
    names = [name for name, effect in effects.keys if effect == "moment"]
    assert sorted(data.moments) == sorted(names)
    for name in names:
        x, values = data.moments[name]
        expected = effects.modal[effects.keys.index((name, "moment"))]
        assert np.all(np.abs(sign * values[:ours.n_modes] - expected) <= tol[0] * scale), name


def imported(bridge, path):
    return replace(bridge, modes_file=str(path), flexural_rigidity=None)


def aligned(a, b):
    """a with each column's sign chosen to match b's."""
    return a * np.sign(np.sum(a * b, axis=0))


@pytest.fixture
def ops():
    return pytest.importorskip("openseespy.opensees")


TEESTA = Girder(span=50.0, flexural_rigidity=6.96e10, mass_per_length=6818.5,
                elements=40, modes=10, damping_ratio=0.05)
TWO_SPAN = Girder(spans=(20.0, 20.0), flexural_rigidity=2.0e10, mass_per_length=1.0e4,
                  elements=40, modes=8, damping_ratio=0.02)


def test_teesta_example_matches_our_beam_and_the_closed_form(ops, tmp_path, capsys):
    out = tmp_path / "teesta.csv"
    code, stdout, err = export(capsys, EXAMPLE, out, "--modes", "10", "--deck-line", "y=0",
                               "--damping", "0.05")
    assert code == 0, err
    assert "10 modes, 2.0074 .. 200.7950 Hz, 41 deck nodes over 50 m" in stdout  # the docs'
    assert "vertical supports at x = 0, 50 m" in stdout
    ours = modal_basis(teesta_bridge())
    theirs = modal_basis(imported(TEESTA, out))       # m kept: normalisation checked
    tol = roundoff_bound(TEESTA, ours)
    lam_error = theirs.omega**2 / ours.omega**2 - 1.0
    assert np.all(np.abs(lam_error) <= tol), (lam_error, tol)
    # Closed form f_n = (n pi / L)^2 sqrt(EI/m) / 2 pi. Consistent mass is a
    # Rayleigh-Ritz bound from above; the cubic Hermite element's error of
    # omega^2 leads with (k h)^4 / 720 (k = n pi / L), later terms negative here.
    k = np.arange(1, 11) * math.pi / 50.0
    exact = k**2 * math.sqrt(6.96e10 / 6818.5)
    rel = theirs.omega**2 / exact**2 - 1.0
    assert np.all(rel >= -tol) and np.all(rel <= (k * 1.25)**4 / 720 + tol), rel
    x = np.linspace(0.0, 50.0, 1001)
    scale = np.abs(ours.shapes(x)).max()
    np.testing.assert_allclose(aligned(theirs.shapes(x), ours.shapes(x)), ours.shapes(x),
                               rtol=0, atol=tol[0] * scale)
    np.testing.assert_allclose(theirs.damping_ratio, 0.05)
    check_moments(TEESTA, out, ours, tol)


def test_two_span_girder_matches_our_beam_and_the_closed_form(ops, tmp_path, capsys):
    nodes = np.linspace(0.0, 40.0, 41)                     # our mesh of TWO_SPAN: 1 m
    np.testing.assert_allclose(beam.mesh(TWO_SPAN).nodes, nodes, atol=1e-12)
    script = beam_script(tmp_path / "two_span.py", nodes, (0.0, 20.0, 40.0), 2.0e10, 1.0e4)
    out = tmp_path / "two_span.csv"
    code, stdout, err = export(capsys, script, out, "--modes", "8", "--deck-nodes", "1-41",
                               "--damping", "0.02")
    assert code == 0, err
    assert "vertical supports at x = 0, 20, 40 m" in stdout
    ours = modal_basis(TWO_SPAN)
    theirs = modal_basis(imported(TWO_SPAN, out))
    tol = roundoff_bound(TWO_SPAN, ours)
    assert np.all(np.abs(theirs.omega**2 / ours.omega**2 - 1.0) <= tol)
    # two equal spans: lambda L = pi, 3.9266 (tan = tanh), 2 pi, 7.0686
    lam_l = np.array([math.pi, 3.92660231, 2 * math.pi, 7.06858275])
    exact = (lam_l / 20.0)**2 * math.sqrt(2.0e10 / 1.0e4)
    rel = theirs.omega[:4]**2 / exact**2 - 1.0
    assert np.all(rel >= -1e-8) and np.all(rel <= (lam_l / 20.0)**4 / 720 + 1e-8), rel
    np.testing.assert_allclose(aligned(theirs.nodal, ours.nodal), ours.nodal, rtol=0,
                               atol=tol[0] * np.abs(ours.nodal).max())
    check_moments(TWO_SPAN, out, ours, tol)


def beam_script_3d(path, up: str, elements=40, span=50.0, ei=6.96e10, m=6818.5):
    """The Teesta span as a 3-D openseespy model with Y or Z up; only the vertical
    translation and the rotation of the vertical plane are free."""
    if up == "z":
        fixity, vecxz = "1, 1, 0, 1, 0, 1", "0.0, -1.0, 0.0"   # uz, ry free; local z = -Y
    else:
        fixity, vecxz = "1, 0, 1, 1, 1, 0", "0.0, 0.0, 1.0"    # uy, rz free; local z = Z
    lines = ["import openseespy.opensees as ops",
             "ops.wipe()",
             "ops.model('basic', '-ndm', 3, '-ndf', 6)",
             f"ops.geomTransf('Linear', 1, {vecxz})"]
    for i in range(elements + 1):
        lines.append(f"ops.node({i + 1}, {i * span / elements!r}, 0.0, 0.0)")
        lines.append(f"ops.fix({i + 1}, {fixity})")
    vertical = 3 if up == "z" else 2
    for end in (1, elements + 1):
        lines.append(f"ops.fix({end}, " + ", ".join("1" if d == vertical else "0"
                                                    for d in range(1, 7)) + ")")
    # elasticBeamColumn 3-D: A, E, G, J, Iy, Iz; E = EI with unit inertias
    for e in range(elements):
        lines.append(f"ops.element('elasticBeamColumn', {e + 1}, {e + 1}, {e + 2}, 1.0, "
                     f"{ei!r}, 1.0, 1.0, 1.0, 1.0, 1, '-mass', {m!r}, '-cMass')")
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("up, dof", [("z", "3"), ("y", "2")])
def test_3d_models_give_the_slope_from_the_rotation_of_the_vertical_plane(
        ops, tmp_path, capsys, up, dof):
    """Z up: dw/dx = -(rotation about Y) (right-hand rule); Y up: +(rotation about
    Z). The slopes written must be our beam's slopes."""
    script = beam_script_3d(tmp_path / "model3d.py", up)
    out = tmp_path / "m3d.csv"
    code, stdout, err = export(capsys, script, out, "--modes", "6", "--deck-line",
                               "y=0,z=0", "--dof", dof)
    assert code == 0, err
    assert "no slope rows" not in stdout and "\nslope," in out.read_text()
    ours = modal_basis(replace(teesta_bridge(), modes=6))
    theirs = modal_basis(imported(replace(TEESTA, modes=6), out))
    tol = roundoff_bound(TEESTA, ours)
    np.testing.assert_allclose(aligned(theirs.nodal, ours.nodal), ours.nodal, rtol=0,
                               atol=tol[0] * np.abs(ours.nodal).max())


def test_normalisation_uses_the_mass_matrix_whatever_the_solver(ops, tmp_path, capsys):
    """-fullGenLapack returns displacement-normalised vectors (OpenSees docs):
    divided by sqrt(phi^T M phi) they are the mass-normalised modes of ARPACK."""
    out = tmp_path / "lapack.csv"
    code, _, err = export(capsys, EXAMPLE, out, "--modes", "4", "--deck-line", "y=0",
                          "--solver", "fullGenLapack")
    assert code == 0, err
    gm_line = next(line for line in out.read_text().splitlines() if "phi^T M phi as" in line)
    gm = np.array(gm_line.split("[kg]:")[1].split(), dtype=float)
    assert np.all(np.abs(gm - 1.0) > 1e-5)                 # really not mass-normalised
    ours = modal_basis(replace(teesta_bridge(), modes=4))
    theirs = modal_basis(imported(replace(TEESTA, modes=4), out))
    tol = roundoff_bound(TEESTA, ours)
    np.testing.assert_allclose(aligned(theirs.nodal, ours.nodal), ours.nodal, rtol=0,
                               atol=tol[0] * np.abs(ours.nodal).max())


@pytest.mark.parametrize("bridge", [TEESTA, TWO_SPAN], ids=["teesta", "two-span"])
def test_crossing_on_opensees_modes_matches_the_beam_path(ops, tmp_path, capsys, bridge):
    """Tolerance: mode n's relative eigenvalue error d_n = roundoff_bound shifts the
    quasi-static response by d_1 and the phase of mode 1 by d_1 omega_1 T / 2 over
    the crossing time T; the shapes differ by d_1 of their size. So the histories
    agree to d_1 (1 + omega_1 T) + 2 d_1 of their largest value."""
    nodes = beam.mesh(bridge).nodes
    script = beam_script(tmp_path / "model.py", nodes, bridge.supports,
                         bridge.flexural_rigidity, bridge.mass_per_length)
    out = tmp_path / "modes.csv"
    code, _, err = export(capsys, script, out, "--modes", str(bridge.modes), "--deck-line",
                          "y=0", "--damping", str(bridge.damping_ratio))
    assert code == 0, err
    scenario = Scenario(bridge=bridge, vehicle=h20_44(), road=Road("A-B", seed=3),
                        run=Run(speed=80 * KMH))
    r1 = simulate(scenario)
    r2 = simulate(replace(scenario, bridge=imported(bridge, out)))
    ours = modal_basis(bridge)
    d1 = roundoff_bound(bridge, ours)[0]
    tol = d1 * (3.0 + ours.omega[0] * r1.t[-1])
    for name in ("midspan_displacement", "front_force", "rear_force", "y_s"):
        scale = np.abs(r1[name]).max()
        assert np.abs(r2[name] - r1[name]).max() <= tol * scale, name


@pytest.mark.parametrize("options, message", [
    (["--deck-line", "y=1"], "--deck-line y=1: no node of the model lies on it"),
    (["--deck-nodes", "1-50"], "--deck-nodes: node 42 is not in the model"),
    (["--deck-line", "y=0", "--modes", "100"], "the eigen analysis (-genBandArpack) failed "
                                               "for 100 modes"),
    (["--deck-line", "y=0", "--dof", "3"], "--dof 3: the vertical translation DOF"),
])
def test_bad_requests_exit_2_with_one_line_and_no_file(ops, tmp_path, capsys, options,
                                                       message):
    out = tmp_path / "modes.csv"
    code, _, err = export(capsys, EXAMPLE, out, *options)
    assert code == 2 and not out.exists() and not list(tmp_path.iterdir())
    (line,) = error_lines(err)
    assert message in line


def test_a_failing_script_exits_2_with_its_error(ops, tmp_path, capsys):
    script = tmp_path / "broken.py"
    script.write_text("import openseespy.opensees as ops\n"
                      "ops.model('basic', '-ndm', 2, '-ndf', 3)\n"
                      "raise KeyError('girder G2')\n")
    code, _, err = export(capsys, script, tmp_path / "m.csv", "--deck-line", "y=0")
    (line,) = error_lines(err)
    assert code == 2 and "model script" in line and "failed: KeyError: 'girder G2'" in line
    assert not (tmp_path / "m.csv").exists()


def test_a_model_too_large_for_the_dense_mass_matrix_uses_arpacks_normalisation(
        ops, tmp_path, capsys, monkeypatch):
    from vbi_cosim import opensees_modes
    monkeypatch.setattr(opensees_modes, "DENSE_MASS_LIMIT", 10)
    out = tmp_path / "big.csv"
    code, _, err = export(capsys, EXAMPLE, out, "--modes", "3", "--deck-line", "y=0")
    assert code == 0, err
    assert "mass-normalised by -genBandArpack" in out.read_text()
    ours = modal_basis(replace(teesta_bridge(), modes=3))
    theirs = modal_basis(imported(replace(TEESTA, modes=3), out))
    tol = roundoff_bound(TEESTA, ours)
    np.testing.assert_allclose(aligned(theirs.nodal, ours.nodal), ours.nodal, rtol=0,
                               atol=tol[0] * np.abs(ours.nodal).max())
    code, _, err = export(capsys, EXAMPLE, tmp_path / "lapack.csv", "--modes", "3",
                          "--deck-line", "y=0", "--solver", "fullGenLapack")
    (line,) = error_lines(err)
    assert code == 2 and "more than 10 for a dense mass matrix" in line
    assert not (tmp_path / "lapack.csv").exists()


def test_repeated_frequencies_exit_2_naming_the_modes(ops, tmp_path, capsys):
    """Equal bending stiffness about both axes with both planes free: each
    frequency twice, which a modes file cannot hold."""
    script = beam_script_3d(tmp_path / "round.py", "z", elements=10)
    text = script.read_text().replace("1, 1, 0, 1, 0, 1)", "1, 0, 0, 1, 0, 0)")
    script.write_text(text + "ops.fix(1, 0, 1, 0, 0, 0, 0)\nops.fix(11, 0, 1, 0, 0, 0, 0)\n")
    out = tmp_path / "m.csv"
    code, _, err = export(capsys, script, out, "--modes", "4", "--deck-line", "y=0",
                          "--dof", "3")
    (line,) = error_lines(err)
    assert code == 2 and "modes 1 and 2 have the same frequency" in line and not out.exists()
