"""Modes of an openseespy model script, sampled along the deck and written as a
modes file (the format of ``vbi_cosim.core.modes_file``).

The engineer's script builds the model (nodes, elements, masses, constraints) with
``openseespy.opensees``; it is run as ``python MODEL.py`` would run it, in this
process. Then OpenSees's own eigen analysis gives the modes, and for each deck
node (sorted by X; x = X - X of the leftmost deck node, so x = 0 is the left end)
the vertical DOF of each eigenvector is the shape and, where the node has the
rotation of that plane, the rotation is the slope. The deck must run along the
global X axis.

What OpenSees gives, and what is done with it (openseespy 3.8):

- ``eigen(solver, N)`` returns the N lowest eigenvalues lambda_n = omega_n^2 and
  stores the eigenvectors at the nodes (``nodeEigenvector(node, mode, dof)``). The
  default ``-genBandArpack`` finds at most (inertial DOFs - 1) modes;
  ``-fullGenLapack`` finds them all, slowly (dense)
  (https://openseespydoc.readthedocs.io/en/latest/src/eigen.html).
- Normalisation: ``-genBandArpack`` returns mass-normalised eigenvectors
  (phi^T M phi = 1), ``-fullGenLapack`` displacement-normalised ones (largest
  component 1) (https://openseespydoc.readthedocs.io/en/latest/src/modalProperties.html,
  notes; ``modalProperties`` reports participation factors but returns no
  generalized masses). This module does not rely on either: it assembles the
  model's mass matrix M (every nodal and element mass, lumped or consistent, with
  the model's constraints) by the ``GimmeMCK`` integrator with coefficients
  (1, 0, 0) and ``printA('-ret')`` of a ``FullGeneral`` system
  (https://openseespydoc.readthedocs.io/en/latest/src/printA.html), computes each
  generalized mass gm_n = phi_n^T M phi_n and divides mode n by sqrt(gm_n). The
  shapes written are therefore mass-normalised over the whole model, which is
  what the ModalBridge's modal equations q_n'' + 2 zeta_n omega_n q_n' +
  omega_n^2 q_n = sum_i phi_n(x_i) P_i need. The dense M costs 8 n^2 bytes; above
  ``DENSE_MASS_LIMIT`` equations the documented mass normalisation of
  ``-genBandArpack`` is used instead (and said so in the file's comment), and the
  other solvers are refused.
- Slopes: for a 2-D model (ndf 3) with the vertical DOF 2, the slope dw/dx is the
  rotation DOF 3; in 3-D (ndf 6) with Y up it is the rotation about Z (DOF 6), with
  Z up minus the rotation about Y (DOF 5, right-hand rule). Without a rotation DOF
  no slope rows are written and the reader uses its spline.
- Modal bending moments (``moment`` rows) of a 2-D model whose supports are
  deck nodes with the vertical DOF restrained, at vbi-cosim's output points
  (``load_effects.output_points`` of the girder on those supports: each midspan,
  each interior support, a fixed end) that are deck nodes joined to the next (or
  the previous) deck node by a 2-D beam element: the element end couple of the
  mass-normalised eigenvector imposed as nodal displacements, ``basicForces`` of
  the element (q(phi) - q(0), so loads already applied do not count), sagging
  positive: -M_i of the element to the right, +M_j of the one to the left at the
  right end (the element end forces k_e phi_e, as vbi-cosim's own beam).
  Otherwise no moment rows are written (the comment says so).

A 3-D model has modes without vertical deck motion (lateral, torsional,
longitudinal); they are written as they are (their shapes along the lane are
small) and cost nothing in the crossing, but a bridge that gives
``mass_per_length`` checks each mode's integral of m phi^2 against 1 and refuses
them: leave ``mass_per_length`` out for such models.

Errors: every problem raises ValueError with one line (the CLI exits with status
2): openseespy missing, the script failing, no or bad deck nodes, fewer modes
found than asked, frequencies not strictly increasing.
"""
from __future__ import annotations

import math
import os
import runpy
import sys
from dataclasses import dataclass

import numpy as np

from . import io
from .core import modes_file

__all__ = ["DENSE_MASS_LIMIT", "OPENSEESPY_MISSING", "SOLVERS", "OpenSeesModes",
           "deck_modes", "import_openseespy", "parse_deck_line", "parse_node_tags",
           "write_opensees_modes"]

SOLVERS = ("genBandArpack", "fullGenLapack", "symmBandLapack")
"""Eigen solvers of OpenSees offered (``eigen('-<solver>', N)``)."""

DENSE_MASS_LIMIT = 5000
"""Largest number of equations for which the dense mass matrix is assembled."""

OPENSEESPY_MISSING = ("openseespy is not installed; it needs Python >= 3.12: "
                      "pip install 'vbi-cosim[opensees]'")

_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class OpenSeesModes:
    """The modes of an OpenSees model along its deck line (SI units)."""

    node_tags: tuple
    """Deck node tags, sorted by X."""
    x: np.ndarray
    """(n_x,) position along the deck [m] from the leftmost deck node."""
    frequencies_hz: np.ndarray
    """(N,) natural frequencies [Hz], increasing."""
    shapes: np.ndarray
    """(n_x, N) vertical deck displacement of each mass-normalised mode [1/sqrt(kg)]."""
    slopes: np.ndarray | None
    """(n_x, N) its slope dw/dx [1/(m sqrt(kg))], or None (no rotation DOF)."""
    generalized_masses: np.ndarray | None
    """(N,) phi_n^T M phi_n of the eigenvectors as OpenSees returned them [kg]; None
    when the documented mass normalisation was used (a large model)."""
    restrained_x: tuple
    """x [m] of the deck nodes whose vertical DOF is restrained (supports)."""
    moments: dict
    """{output point name: (x [m], (N,) modal bending moment [N m/sqrt(kg)], sagging
    positive)}; empty when not available (see ``_modal_moments``)."""
    solver: str
    """The eigen solver used."""


def import_openseespy():
    """The ``openseespy.opensees`` module; ValueError ``OPENSEESPY_MISSING`` if it
    cannot be imported."""
    try:
        import openseespy.opensees as ops
    except ImportError:
        here = sys.version_info[:2]
        raise ValueError(OPENSEESPY_MISSING + (f" (this is Python {here[0]}.{here[1]})"
                                               if here < (3, 12) else "")) from None
    return ops


def parse_node_tags(text: str) -> tuple:
    """Node tags from '1,2,3' or ranges '1-41' (mixed: '1-20,31'), in the order given."""
    tags = []
    for item in (t.strip() for t in str(text).split(",")):
        try:
            if "-" in item[1:]:
                a, b = item.split("-", 1)
                first, last = int(a), int(b)
                if last < first:
                    raise ValueError
                tags.extend(range(first, last + 1))
            else:
                tags.append(int(item))
        except ValueError:
            raise ValueError(f"--deck-nodes {text!r}: {item!r} is not a node tag or a "
                             "range a-b; expected e.g. 1-41 or 1,2,3") from None
    return tuple(tags)


def parse_deck_line(text: str) -> dict:
    """{axis index: coordinate [m]} from 'y=0' or 'y=0,z=7.5' (axes x, y, z)."""
    line = {}
    for item in (t.strip() for t in str(text).split(",")):
        axis, _, value = item.partition("=")
        axis = axis.strip().lower()
        try:
            coordinate = float(value)
        except ValueError:
            coordinate = math.nan
        if axis not in _AXES or not math.isfinite(coordinate):
            raise ValueError(f"--deck-line {text!r}: {item!r} is not AXIS=VALUE with AXIS "
                             "x, y or z; expected e.g. y=0 or y=0,z=7.5")
        line[_AXES[axis]] = coordinate
    return line


def _one_line(exc: Exception) -> str:
    """The exception as ``Type: first line``; OpenSees's own message is on stderr."""
    text = str(exc).strip().splitlines()
    if type(exc).__name__ == "OpenSeesError":
        return "OpenSeesError (OpenSees's message is printed above)"
    return f"{type(exc).__name__}{': ' + text[0] if text else ''}"


def _run_model_script(path: str) -> None:
    """Run the script as ``python path`` would (``__name__ == '__main__'``, its folder
    first on sys.path); any failure becomes a one-line ValueError."""
    if not os.path.isfile(path):
        raise ValueError(f"model script {path!r}: no such file")
    folder = os.path.dirname(os.path.abspath(path))
    saved_argv, saved_path = sys.argv[:], sys.path[:]
    sys.argv[:] = [path]
    sys.path.insert(0, folder)
    try:
        runpy.run_path(path, run_name="__main__")
    except SystemExit as exc:
        if exc.code not in (None, 0):
            raise ValueError(f"model script {path!r} exited with status {exc.code}") from None
    except Exception as exc:
        raise ValueError(f"model script {path!r} failed: {_one_line(exc)}") from None
    finally:
        sys.argv[:], sys.path[:] = saved_argv, saved_path


def _select_deck_nodes(ops, tags, line) -> tuple:
    """Deck node tags sorted by X: the given tags, or every node on the line."""
    model = tuple(int(t) for t in ops.getNodeTags())
    if not model:
        raise ValueError("the model script built no nodes (no deck nodes)")
    if tags is not None:
        missing = sorted(set(tags) - set(model))
        if missing:
            raise ValueError(f"--deck-nodes: node {missing[0]} is not in the model "
                             f"({len(model)} nodes, tags {min(model)}..{max(model)})")
        chosen = tuple(dict.fromkeys(tags))
    else:
        coords = np.array([ops.nodeCoord(t) + [0.0] * (3 - len(ops.nodeCoord(t)))
                           for t in model])
        extent = max(float(np.ptp(coords, axis=0).max()), 1.0)
        on = np.ones(len(model), dtype=bool)
        for axis, value in line.items():
            on &= np.abs(coords[:, axis] - value) <= 1e-6 * extent
        chosen = tuple(t for t, keep in zip(model, on) if keep)
        if not chosen:
            where = ", ".join(f"{'xyz'[a]}={v:g}" for a, v in line.items())
            raise ValueError(f"--deck-line {where}: no node of the model lies on it "
                             f"(tolerance {1e-6 * extent:g} m): no deck nodes")
    if len(chosen) < 2:
        raise ValueError(f"deck nodes {chosen}: at least two are needed (no deck line)")
    chosen = tuple(sorted(chosen, key=lambda t: ops.nodeCoord(t)[0]))
    xs = [ops.nodeCoord(t)[0] for t in chosen]
    for (a, xa), (b, xb) in zip(zip(chosen, xs), zip(chosen[1:], xs[1:])):
        if xb - xa <= 1e-9 * max(abs(xs[-1] - xs[0]), 1.0):
            raise ValueError(f"deck nodes {a} and {b} share X = {xa:g} m: give one node "
                             "per place along the deck")
    return chosen


def _slope_dof(ndm: int, ndf: int, dof: int):
    """(rotation DOF, sign) with slope dw/dx = sign * rotation, or None."""
    if ndm == 2 and ndf == 3 and dof == 2:
        return 3, 1.0
    if ndm == 3 and ndf == 6 and dof == 2:
        return 6, 1.0
    if ndm == 3 and ndf == 6 and dof == 3:
        return 5, -1.0
    return None


def _eigen(ops, n_modes: int, solver: str) -> np.ndarray:
    try:
        lam = ops.eigen(f"-{solver}", n_modes)
    except Exception as exc:
        raise ValueError(f"the eigen analysis (-{solver}) failed for {n_modes} modes "
                         f"({_one_line(exc)}); -genBandArpack finds at most the number "
                         "of DOFs with mass less one: ask fewer with --modes or try "
                         "--solver fullGenLapack") from None
    lam = np.atleast_1d(np.asarray(lam, dtype=float))
    if lam.size < n_modes:
        raise ValueError(f"the eigen analysis (-{solver}) found {lam.size} of the "
                         f"{n_modes} modes asked (-genBandArpack finds at most the "
                         "number of DOFs with mass less one); ask fewer with --modes")
    bad = np.flatnonzero(~(lam > 0.0))
    if bad.size:
        raise ValueError(f"mode {bad[0] + 1} has eigenvalue {lam[bad[0]]:g} <= 0: the "
                         "model is a mechanism (a rigid-body motion is not restrained)")
    lam = lam[:n_modes]
    same = np.flatnonzero(np.diff(lam) <= 1e-12 * lam[1:])
    if same.size:
        k = int(same[0])
        raise ValueError(f"modes {k + 1} and {k + 2} have the same frequency "
                         f"{math.sqrt(lam[k]) / (2 * math.pi):.9g} Hz (a symmetric "
                         "model?); a modes file needs strictly increasing frequencies")
    return lam


def _eigenvectors(ops, tags, n_modes: int) -> dict:
    """{tag: (ndf, N) eigenvector components}."""
    return {t: np.array([[ops.nodeEigenvector(t, k + 1, d + 1) for k in range(n_modes)]
                         for d in range(len(ops.nodeDisp(t)))]) for t in tags}


def _mass_matrix(ops) -> np.ndarray:
    """The model's assembled mass matrix (equation numbering of ``nodeDOFs``).

    ``analyze`` of a GimmeMCK (1, 0, 0) step forms A = M; it may then fail to
    solve with a singular M (massless rotations of a lumped mass), which leaves A
    formed and is harmless here; OpenSees prints a warning then."""
    ops.wipeAnalysis()
    ops.system("FullGeneral")
    ops.numberer("Plain")
    ops.constraints("Transformation")
    ops.algorithm("Linear")
    ops.integrator("GimmeMCK", 1.0, 0.0, 0.0)
    ops.analysis("Transient")
    ops.analyze(1, 0.0)
    n = int(ops.systemSize())
    return np.array(ops.printA("-ret"), dtype=float).reshape(n, n)


def _generalized_masses(ops, vectors: dict, n_modes: int) -> np.ndarray:
    mass = _mass_matrix(ops)
    v = np.zeros((mass.shape[0], n_modes))
    for tag, components in vectors.items():
        for d, eq in enumerate(ops.nodeDOFs(tag)):
            if eq >= 0:
                v[eq] = components[d]
    gm = np.einsum("in,ij,jn->n", v, mass, v)
    bad = np.flatnonzero(~(gm > 0.0))
    if bad.size:
        raise ValueError(f"mode {bad[0] + 1} has generalized mass {gm[bad[0]]:g} <= 0: "
                         "the model's mass matrix could not be assembled")
    return gm


def _normalisation(ops, vectors: dict, n_modes: int, solver: str):
    """(N,) generalized masses of the eigenvectors, or None where ARPACK's mass
    normalisation is relied on (a model beyond ``DENSE_MASS_LIMIT``)."""
    n_eq = int(ops.systemSize())
    if n_eq <= DENSE_MASS_LIMIT:
        return _generalized_masses(ops, vectors, n_modes)
    if solver == "genBandArpack":
        return None
    raise ValueError(f"the model has {n_eq} equations, more than {DENSE_MASS_LIMIT} for "
                     "a dense mass matrix: use --solver genBandArpack, whose modes are "
                     "mass-normalised")


def _deck_samples(ops, tags, vectors: dict, dof: int, scale):
    """(x, shapes, slopes or None) of the scaled eigenvectors at the deck nodes."""
    x0 = ops.nodeCoord(tags[0])[0]
    x = np.array([ops.nodeCoord(t)[0] - x0 for t in tags])
    shapes = np.array([vectors[t][dof - 1] for t in tags]) * scale
    rotation = _slope_dof(len(ops.nodeCoord(tags[0])), vectors[tags[0]].shape[0], dof)
    if rotation is None:
        return x, shapes, None
    r, sign = rotation
    return x, shapes, sign * np.array([vectors[t][r - 1] for t in tags]) * scale


def _restrained_x(ops, tags, x, dof: int) -> tuple:
    return tuple(float(xi) for t, xi in zip(tags, x) if ops.nodeDOFs(t)[dof - 1] < 0)


def _moment_points(ops, tags, x, restrained) -> tuple:
    """The output points with a moment of the girder on the restrained deck nodes
    (both ends among them), else ()."""
    from .core.load_effects import output_points
    from .core.params import Girder

    span = float(x[-1])
    if len(restrained) < 2 or restrained[0] > 1e-9 * span \
            or restrained[-1] < span * (1 - 1e-9):
        return ()
    ends = tuple("fixed" if ops.nodeDOFs(t)[2] < 0 else "pinned" for t in (tags[0], tags[-1]))
    try:
        girder = Girder(spans=tuple(float(s) for s in np.diff(restrained)),
                        end_supports=ends, modes_file="(the modes being written)")
    except ValueError:                                 # supports vbi-cosim cannot take
        return ()
    return tuple(p for p in output_points(girder) if "moment" in p.effects)


def _modal_moments(ops, tags, x, restrained, vectors, scale, n_modes) -> dict:
    """{name: (x, (N,) moments)} at the moment points that are deck nodes with a
    2-D beam element to a neighbouring deck node (module docstring)."""
    points = _moment_points(ops, tags, x, restrained)
    if not points:
        return {}
    elements = {frozenset(int(n) for n in ops.eleNodes(e)): int(e) for e in ops.getEleTags()}
    span = float(x[-1])
    chosen = {}
    for p in points:
        k = int(np.argmin(np.abs(x - p.x)))
        if abs(x[k] - p.x) > 1e-9 * span:
            continue
        right = elements.get(frozenset((tags[k], tags[k + 1]))) if k + 1 < len(tags) else None
        left = elements.get(frozenset((tags[k], tags[k - 1]))) if k > 0 else None
        if right is not None and list(ops.eleNodes(right))[0] == tags[k]:
            chosen[p.name] = (p.x, right, 1, -1.0)      # -M_i: sagging at the left end
        elif left is not None and list(ops.eleNodes(left))[1] == tags[k]:
            chosen[p.name] = (p.x, left, 2, 1.0)        # +M_j: sagging at the right end
    if not chosen:
        return {}

    def end_couples(mode):                            # mode 0: zero displacements
        for tag, components in vectors.items():
            for d in range(components.shape[0]):
                value = components[d, mode - 1] if mode else 0.0
                ops.setNodeDisp(tag, d + 1, float(value), "-commit")
        out = {}
        for name, (_, e, i, sign) in chosen.items():
            q = ops.eleResponse(e, "basicForces")
            if len(q) != 3:
                return None                              # not a 2-D beam element
            out[name] = sign * q[i]
        return out

    base = end_couples(0)
    if base is None:
        return {}
    values = {name: np.empty(n_modes) for name in chosen}
    for n in range(1, n_modes + 1):
        couples = end_couples(n)
        for name in chosen:
            values[name][n - 1] = couples[name] - base[name]
    return {name: (chosen[name][0], values[name] * scale) for name in chosen}


def deck_modes(model_script: str, n_modes: int, *, deck_nodes=None, deck_line=None,
               dof: int = 2, solver: str = "genBandArpack", progress=None) -> OpenSeesModes:
    """Run ``model_script``, its eigen analysis for ``n_modes`` modes, and sample the
    mass-normalised modes at the deck nodes (``deck_nodes``: tags; or ``deck_line``:
    {axis index: coordinate}, every node on it). ``dof``: the vertical translation
    DOF (1-based). ``progress(text)`` is told what runs. The OpenSees domain is
    wiped before and after. Raises ValueError (module docstring)."""
    if (deck_nodes is None) == (deck_line is None):
        raise ValueError("give the deck as node tags or as a deck line, one of them")
    if isinstance(n_modes, bool) or not isinstance(n_modes, int) or n_modes < 1:
        raise ValueError(f"--modes {n_modes!r}: expected a whole number >= 1")
    if solver not in SOLVERS:
        raise ValueError(f"--solver {solver!r}: unknown; allowed: {', '.join(SOLVERS)}")
    say = progress or (lambda text: None)
    ops = import_openseespy()
    ops.wipe()
    try:
        say(f"running the model script {model_script}")
        _run_model_script(model_script)
        tags = _select_deck_nodes(ops, deck_nodes, deck_line)
        ndm = len(ops.nodeCoord(tags[0]))
        ndf = len(ops.nodeDisp(tags[0]))
        if isinstance(dof, bool) or not isinstance(dof, int) or not 1 <= dof <= min(ndm, ndf):
            raise ValueError(f"--dof {dof!r}: the vertical translation DOF must be 1 .. "
                             f"{min(ndm, ndf)} (the model has ndm {ndm}, ndf {ndf})")
        say(f"eigen analysis (-{solver}) for {n_modes} modes")
        freq = np.sqrt(_eigen(ops, n_modes, solver)) / (2.0 * math.pi)
        say("eigen analysis done; normalising the modes")
        vectors = _eigenvectors(ops, ops.getNodeTags(), n_modes)
        gm = _normalisation(ops, vectors, n_modes, solver)
        scale = 1.0 if gm is None else 1.0 / np.sqrt(gm)
        x, shapes, slopes = _deck_samples(ops, tags, vectors, dof, scale)
        restrained = _restrained_x(ops, tags, x, dof)
        moments = {}
        if (ndm, ndf, dof) == (2, 3, 2):
            moments = _modal_moments(ops, tags, x, restrained, vectors, scale, n_modes)
    finally:
        ops.wipe()
    return OpenSeesModes(node_tags=tags, x=x, frequencies_hz=freq, shapes=shapes,
                         slopes=slopes, generalized_masses=gm, restrained_x=restrained,
                         moments=moments, solver=solver)


def _comment(model_script: str, modes: OpenSeesModes, dof: int) -> str:
    try:
        from importlib.metadata import version
        source = f"openseespy {version('openseespy')}"
    except Exception:                                      # a source build of OpenSees
        source = "openseespy"
    tags = modes.node_tags
    norm = ("each mode divided by sqrt(phi^T M phi) of the model's mass matrix; "
            "phi^T M phi as OpenSees gave them [kg]: "
            + " ".join(f"{g:.9g}" for g in modes.generalized_masses)
            if modes.generalized_masses is not None
            else "mass-normalised by -genBandArpack (model too large for the dense "
                 "mass-matrix check)")
    return "\n".join([
        f"modes of {os.path.basename(model_script)} by {source}, eigen -{modes.solver}",
        f"vertical DOF {dof} of {len(tags)} deck nodes {tags[0]} .. {tags[-1]} (sorted by "
        "X; x from the leftmost)",
        f"normalisation: {norm}",
        "deck nodes with the vertical DOF restrained at x = "
        + (", ".join(f"{v:g}" for v in modes.restrained_x) or "none") + " m",
        "modal bending moments: " + (
            "from the element end forces of each mode at " + ", ".join(modes.moments)
            if modes.moments else "not provided")])


def write_opensees_modes(model_script: str, out: str, n_modes: int, *,
                         damping_ratio: float, deck_nodes=None, deck_line=None,
                         dof: int = 2, solver: str = "genBandArpack",
                         progress=None) -> OpenSeesModes:
    """``deck_modes`` written to ``out`` as a modes file with one ``damping_ratio``
    [-] for every mode (atomically: a failure leaves no file). Returns the modes."""
    if isinstance(damping_ratio, bool) or not isinstance(damping_ratio, (int, float)) \
            or not 0.0 <= damping_ratio < 1.0:
        raise ValueError(f"--damping {damping_ratio!r}: expected a ratio in [0, 1)")
    modes = deck_modes(model_script, n_modes, deck_nodes=deck_nodes, deck_line=deck_line,
                       dof=dof, solver=solver, progress=progress)
    with io.atomic_path(out) as tmp:
        modes_file.write_modes(tmp, modes.x, modes.frequencies_hz, damping_ratio,
                               modes.shapes, modes.slopes, moments=modes.moments,
                               comment=_comment(model_script, modes, dof))
    return modes
