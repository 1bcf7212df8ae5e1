"""Euler-Bernoulli beam finite elements: verbs over arrays.

Two-node Hermite elements with DOFs (w, w') per node, consistent mass. Global DOF
order is [w_0, w'_0, w_1, w'_1, ...]; w is positive upward.
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .params import Bridge

__all__ = ["BeamMesh", "assemble", "assemble_mesh", "condense_rotations",
           "element_coordinates", "element_matrices", "free_dofs", "hermite",
           "hermite_functions", "hermite_interpolate", "mesh", "section_at",
           "simply_supported_dofs"]


@dataclass(frozen=True)
class BeamMesh:
    """Nodes, element sections and supports of a girder (SI units)."""

    nodes: np.ndarray
    """(ne + 1,) node positions x [m], increasing from 0 to the deck length."""
    lengths: np.ndarray
    """(ne,) element lengths [m]."""
    flexural_rigidity: np.ndarray
    """(ne,) EI of each element [N m^2]."""
    mass_per_length: np.ndarray
    """(ne,) m of each element [kg/m]."""
    restrained: np.ndarray
    """Indices of the fixed DOFs: the deflection at every support, the rotation at
    a fixed end."""
    uniform: bool
    """Equal elements of length span / ne from x = 0 (the single simple span)."""

    @property
    def elements(self) -> int:
        return self.lengths.size

    @property
    def n_dof(self) -> int:
        return 2 * (self.lengths.size + 1)


def _distribute(lengths: np.ndarray, elements: int) -> np.ndarray:
    """Elements per stretch, in proportion to the lengths (largest remainder), at
    least one each, ``elements`` in total."""
    n = np.ones(lengths.size, dtype=int)
    share = lengths / lengths.sum() * elements
    for _ in range(elements - lengths.size):       # each next element to the stretch
        n[np.argmax(share / n)] += 1               # with the longest elements
    return n


def mesh(bridge: Bridge) -> BeamMesh:
    """The FE mesh of a beam bridge: a node at every ``bridge.node_breaks`` (supports,
    midspans, segment ends), ``bridge.elements`` elements, each with the section of
    the span or segment its middle lies in."""
    ne = bridge.elements
    if bridge.is_simple:
        le = bridge.span / ne
        lengths = np.full(ne, le)
        nodes = np.arange(ne + 1) * le
        nodes[-1] = bridge.span
        ei = np.full(ne, float(bridge.flexural_rigidity))
        m = np.full(ne, float(bridge.mass_per_length))
        return BeamMesh(nodes, lengths, ei, m, np.array([0, 2 * ne]), uniform=True)
    breaks = np.array(bridge.node_breaks)
    counts = _distribute(np.diff(breaks), ne)
    nodes = np.concatenate([np.linspace(a, b, c + 1)[:-1]
                            for a, b, c in zip(breaks[:-1], breaks[1:], counts)]
                           + [breaks[-1:]])
    lengths = np.diff(nodes)
    ei, m = section_at(bridge, 0.5 * (nodes[:-1] + nodes[1:]))
    supports = np.array(bridge.supports)
    support_nodes = np.searchsorted(nodes, supports - 1e-9 * bridge.span)
    restrained = list(2 * support_nodes)
    if bridge.end_supports[0] == "fixed":
        restrained.append(1)
    if bridge.end_supports[1] == "fixed":
        restrained.append(2 * ne + 1)
    return BeamMesh(nodes, lengths, ei, m, np.array(sorted(restrained)), uniform=False)


def section_at(bridge: Bridge, x) -> tuple[np.ndarray, np.ndarray]:
    """(EI [N m^2], m [kg/m]) at points x [m]: the value of the span x lies in,
    overridden by a segment that contains x; NaN for a value the bridge does not
    give (a modes-file bridge). At a span or segment boundary: the right side's."""
    x = np.asarray(x, dtype=float)
    supports = np.array(bridge.supports)
    n_spans = len(bridge.span_lengths)
    span_of = np.clip(np.searchsorted(supports, x, side="right") - 1, 0, n_spans - 1)
    out = []
    for value, name in ((bridge.flexural_rigidity, "flexural_rigidity"),
                        (bridge.mass_per_length, "mass_per_length")):
        per_span = np.full(n_spans, np.nan) if value is None else \
            np.array(np.broadcast_to(value, n_spans), dtype=float)
        v = per_span[span_of]
        for seg in bridge.segments:
            v = np.where((x >= seg.start) & (x < seg.end), getattr(seg, name), v)
        out.append(v)
    return out[0], out[1]


def assemble_mesh(beam_mesh: BeamMesh) -> tuple[np.ndarray, np.ndarray]:
    """Global stiffness and mass matrices of the free (unsupported) beam, each
    (2(ne+1))^2."""
    n = beam_mesh.n_dof
    k = np.zeros((n, n))
    m = np.zeros((n, n))
    cache = {}
    for e, key in enumerate(zip(beam_mesh.flexural_rigidity, beam_mesh.mass_per_length,
                                beam_mesh.lengths)):
        if key not in cache:
            cache[key] = element_matrices(*key)
        ke, me = cache[key]
        s = slice(2 * e, 2 * e + 4)
        k[s, s] += ke
        m[s, s] += me
    return k, m


def free_dofs(beam_mesh: BeamMesh) -> np.ndarray:
    """Indices of the DOFs the supports leave free."""
    return np.setdiff1d(np.arange(beam_mesh.n_dof), beam_mesh.restrained)


def element_matrices(flexural_rigidity: float, mass_per_length: float,
                     length: float) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness [N/m ...] and consistent mass [kg ...] of one Hermite element."""
    l = length
    k = flexural_rigidity / l**3 * np.array([
        [12, 6 * l, -12, 6 * l],
        [6 * l, 4 * l**2, -6 * l, 2 * l**2],
        [-12, -6 * l, 12, -6 * l],
        [6 * l, 2 * l**2, -6 * l, 4 * l**2]])
    m = mass_per_length * l / 420 * np.array([
        [156, 22 * l, 54, -13 * l],
        [22 * l, 4 * l**2, 13 * l, -3 * l**2],
        [54, 13 * l, 156, -22 * l],
        [-13 * l, -3 * l**2, -22 * l, 4 * l**2]])
    return k, m


def assemble(bridge: Bridge) -> tuple[np.ndarray, np.ndarray]:
    """Global stiffness and mass matrices of the free beam, (2(ne+1))^2 each, on
    ``mesh(bridge)``."""
    return assemble_mesh(mesh(bridge))


def simply_supported_dofs(elements: int) -> np.ndarray:
    """Indices of the free DOFs of a simply supported beam (end deflections fixed)."""
    n = 2 * (elements + 1)
    return np.setdiff1d(np.arange(n), [0, n - 2])


def condense_rotations(k: np.ndarray, m: np.ndarray, translational: np.ndarray,
                       rotational: np.ndarray):
    """Static condensation of the rotations (the paper's eqs. 15-16).

    Returns (k_hat, m_hat, recovery) with k_hat = k_tt - k_to k_oo^-1 k_ot,
    m_hat = m_tt and rotations = recovery @ deflections.
    """
    k_tt = k[np.ix_(translational, translational)]
    k_to = k[np.ix_(translational, rotational)]
    k_oo = k[np.ix_(rotational, rotational)]
    recovery = -scipy.linalg.solve(k_oo, k_to.T, assume_a="pos")
    k_hat = k_tt + k_to @ recovery
    return 0.5 * (k_hat + k_hat.T), m[np.ix_(translational, translational)], recovery


def hermite(xi: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Hermite shape functions and their x-derivatives at local coordinates xi in
    [0, 1] of an element of the given length (a number or an array broadcast with
    xi); each xi.shape + (4,)."""
    return hermite_functions(xi, length, False), hermite_functions(xi, length, True)


def _hermite_columns(xi, length, derivative: bool) -> tuple:
    """The four shape functions (or x-derivatives) at xi, as four values of the
    type of xi: the one set of expressions for arrays and for Python floats."""
    x2 = xi * xi
    if derivative:
        return ((6.0 * x2 - 6.0 * xi) / length, 1.0 - 4.0 * xi + 3.0 * x2,
                (6.0 * xi - 6.0 * x2) / length, 3.0 * x2 - 2.0 * xi)
    x3 = x2 * xi
    return (1.0 - 3.0 * x2 + 2.0 * x3, length * (xi - 2.0 * x2 + x3),
            3.0 * x2 - 2.0 * x3, length * (x3 - x2))


def hermite_functions(xi: np.ndarray, length: float, derivative: bool) -> np.ndarray:
    """The Hermite shape functions at local coordinates xi (``derivative`` False)
    or their x-derivatives (True), xi.shape + (4,); see :func:`hermite`."""
    xi = np.asarray(xi, dtype=float)
    f = np.empty(xi.shape + (4,))
    for k, column in enumerate(_hermite_columns(xi, length, derivative)):
        f[..., k] = column
    return f


def element_coordinates(x, span: float, elements: int, nodes=None):
    """(on, e, xi, le) of points x [m]: on the deck [0, span] or not, the element
    e each lies in (clipped to the deck), its local coordinate xi in [0, 1] and the
    element length le. ``nodes`` None: equal elements of span / elements."""
    x = np.asarray(x, dtype=float)
    on = (x >= 0.0) & (x <= span)
    # minimum/maximum rather than np.clip: the same values at a fraction of the
    # call cost for the few points of a co-simulation step
    xc = np.minimum(np.maximum(x, 0.0), span)
    if nodes is None:
        le = span / elements
        e = np.minimum((xc // le).astype(int), elements - 1)
        xi = xc / le - e
    else:
        e = np.searchsorted(nodes, xc, side="right") - 1
        e = np.minimum(np.maximum(e, 0), elements - 1)
        le = nodes[e + 1] - nodes[e]
        xi = (xc - nodes[e]) / le
    return on, e, xi, le


def _point_coordinates(x: float, span: float, elements: int, nodes=None) -> tuple:
    """``element_coordinates`` of one point given as a Python float, with the
    same floating-point operations on the deck (bisect_right is searchsorted's
    side="right"); off the deck (or NaN) any element, as its value is zero."""
    if not 0.0 <= x <= span:               # off the deck (or NaN): zeroed by the caller
        return False, 0, 0.0, 1.0
    if nodes is None:
        le = span / elements
        e = int(x // le)
        if e > elements - 1:
            e = elements - 1
        return True, e, x / le - e, le
    e = min(max(bisect.bisect_right(nodes, x) - 1, 0), elements - 1)
    le = float(nodes[e + 1] - nodes[e])
    return True, e, (x - float(nodes[e])) / le, le


_ELEMENT_DOFS = np.arange(4)


def shape_functions_at(x, span: float, elements: int, nodes=None,
                       derivative: bool = False) -> tuple:
    """(on, e, f) of points x [m]: on the deck [0, span] or not, the element e each
    lies in, and the Hermite shape functions (``derivative``: their x-derivatives)
    there, f of shape x.shape + (4,); off the deck e and f are those of some
    element, for the caller to zero.

    x given as a tuple of Python floats (the few contact points of a
    co-simulation step) is located and its shape functions evaluated with
    scalar arithmetic, the same operations as for an array (equal bit for bit),
    at a fraction of the cost of array calls on a few points."""
    if type(x) is tuple:
        located = [_point_coordinates(float(v), span, elements, nodes) for v in x]
        on = np.array([p[0] for p in located], dtype=bool)
        e = np.array([p[1] for p in located], dtype=np.intp)
        f = np.array([_hermite_columns(p[2], p[3], derivative) for p in located],
                     dtype=float).reshape(len(x), 4)
        return on, e, f
    on, e, xi, le = element_coordinates(x, span, elements, nodes)
    return on, e, hermite_functions(xi, le, derivative)


def hermite_interpolate(nodal: np.ndarray, x, span: float, elements: int, nodes=None,
                        derivative: bool = False) -> np.ndarray:
    """Hermite interpolation of nodal fields [w, w'] (2 (elements + 1), K) at points
    x (or its x-derivative), shape x.shape + (K,); zero off the deck. x may be a
    tuple of Python floats (located with scalar arithmetic, as in
    :func:`shape_functions_at`; equal bit for bit)."""
    if type(x) is tuple:
        return _interpolate_points(nodal, x, span, elements, nodes, derivative)
    on, e, xi, le = element_coordinates(x, span, elements, nodes)
    f = hermite_functions(xi, le, derivative)
    dofs = 2 * e[..., None] + _ELEMENT_DOFS          # (..., 4)
    values = np.einsum("...k,...kn->...n", f, nodal[dofs])
    return values if on.all() else np.where(on[..., None], values, 0.0)


def _interpolate_points(nodal, points: tuple, span, elements, nodes, derivative):
    n = len(points)
    f, dofs, off = [], [], []
    for i, x in enumerate(points):
        on, e, xi, le = _point_coordinates(float(x), span, elements, nodes)
        if not on:
            off.append(i)
        f.append(_hermite_columns(xi, le, derivative))
        dofs.append((2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3))
    if len(off) == n:                     # every point off the deck (before, after)
        return np.zeros((n,) + nodal.shape[1:])
    values = np.einsum("...k,...kn->...n", np.array(f, dtype=float).reshape(n, 4),
                       nodal[np.array(dofs, dtype=np.intp).reshape(n, 4)])
    if off:
        values[off] = 0.0
    return values
