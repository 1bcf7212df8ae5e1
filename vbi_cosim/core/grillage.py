"""A girder-and-slab grillage: n girders along x, transverse slab strips, bending
and torsion; its modes, the mode shapes along any lane line, and load effects at
points of the deck (girder deflections and moments, bearing reactions).

The bridge is a ``params.Girder`` with ``girders`` (``params.Girders``: count,
spacing, the girder and slab section) over its ``spans``, with its ``elements``
(girder elements along the deck), ``modes`` and ``damping_ratio``.

Geometry and DOFs (SI units, ``docs/physics.md`` sections 2 and 9). x runs along
the deck from the left end, y across it from the deck axis, z up. Girder g
(g = 1 .. n) lies on the line y_g = (g - (n + 1) / 2) s, s the spacing, girder 1 at
the smallest y. The x mesh is that of the line beam of the same spans
(``beam.mesh``: a node at every support and midspan). Each node (g, j) has three
DOFs, in this order: the deflection w (up positive), its slope w_x = dw/dx and its
slope across the deck w_y = dw/dy (the rotation about x; the rotation about y is
-w_x). Global DOF 3 (g n_x + j) + (0, 1, 2).

Members:
- girder elements between nodes j, j+1 of one girder: Hermite bending on
  (w, w_x) with EI and the consistent mass m (``beam.element_matrices``), and
  St-Venant torsion on w_y (linear, GJ / l [[1, -1], [-1, 1]]) with the consistent
  torsional mass I_m l / 6 [[2, 1], [1, 2]] (I_m the mass moment of inertia per
  length about the girder axis);
- transverse slab strips on every ``transverse_every``-th node line across x
  (and always on the support lines and the last line), one member between each
  pair of adjacent girders: Hermite bending on (w, w_y) with EI = slab EI per
  width x the strip's tributary width (half the distance to the neighbouring
  strip lines on each side), torsion on w_x with GJ = slab GJ per width x that
  width. Strips carry no mass: the girder mass per length includes its share of
  the slab.

Supports: w = 0 under every girder at every support (a bearing per girder; with
``twist_fixed_at_supports`` also w_y = 0 there). A
rotation no member resists (w_y on a node line without a strip when GJ = 0) is
held fixed; DOFs without mass (w_y when I_m = 0) are condensed statically before
the eigenproblem (exact: they carry no inertia) and recovered in the mode vectors.

Modes: the lowest ``modes`` of K phi = omega^2 M phi, mass-normalised over the whole
model (phi^T M phi = 1 with the full M), each signed so that its first clearly
non-zero girder deflection (girder 1 first, left to right) is positive.

Shapes along a lane line y = const (``lane_weights``): between the girders a and
b = a + 1 around y (y_a <= y <= y_b; a lane must lie between the outer girders),
with eta = (y - y_a) / s,

    w(x, y) = H_1(eta) W_a(x) + H_2(eta) T_a(x) + H_3(eta) W_b(x) + H_4(eta) T_b(x),

H the Hermite shape functions of the transverse members (length s) over the
girders' deflections W_g and cross slopes T_g (rotations about x); along x, W_g is
the Hermite interpolation of girder g's (w, w_x) in the element x lies in (the
girders' own shape functions) and T_g the linear interpolation of its w_y (the
shape functions of its torsion element). The x-derivative is the same with the
x-derivatives of those along-x functions. On a girder line the lane shape is the
girder's own Hermite shape. The same weights give the consistent nodal loads of a
wheel force at (x, y), so shapes and loads are one operator (reciprocal).

Load effects (``deck_effects``): at each girder's midspans the deflection and the
bending moment (sagging positive, from the girder element's end forces
k_e u_e - f_e, the load's own share f_e being its weight on that girder, as
``load_effects`` does for the line beam), at each girder's supports the bearing
reaction (up positive; K u - f at the restrained DOF). Static influence lines come
from the full static flexibility of the grillage by unit loads (Mueller-Breslau,
G = -N . v with v = K_ff^-1 c), and the dynamic effects use the same
mode-acceleration form as ``load_effects``:
E(t) = E_static(F(t)) + sum_n E_n (q_n - p_n / omega_n^2), p_n = -sum_i phi_n(x_i, y_i) F_i.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg

from . import beam
from .load_effects import EFFECT_UNITS
from .modal import ModalBasis
from .params import Bridge, Girder

__all__ = ["DeckEffects", "DeckMesh", "DeckModes", "DeckPoint", "LaneBasis", "LaneEffects",
           "assemble", "deck_effects", "deck_mesh", "deck_modes", "girder_lines",
           "lane_basis", "lane_effects", "lane_weights", "line_girder", "on_wheel_lanes",
           "response_points"]

_W, _WX, _WY = 0, 1, 2


def line_girder(bridge: Bridge) -> Girder:
    """One girder of the deck as a line beam (``params.Girder``): its mesh is the
    deck's x mesh."""
    g = bridge.girders
    return Girder(spans=bridge.span_lengths, flexural_rigidity=g.flexural_rigidity,
                  mass_per_length=g.mass_per_length, elements=bridge.elements, modes=1)


def girder_lines(bridge: Bridge) -> np.ndarray:
    """(n,) y of each girder [m] from the deck axis, girder 1 first (smallest y)."""
    return np.array(bridge.girders.lines)


@dataclass(frozen=True)
class DeckMesh:
    """Nodes and members of a grillage."""

    x: np.ndarray
    """(n_x,) node positions along every girder [m]."""
    y: np.ndarray
    """(n,) girder lines [m]."""
    strips: np.ndarray
    """Indices j of the node lines with transverse strips."""
    strip_width: np.ndarray
    """(len(strips),) tributary width of each strip line [m]."""
    support_nodes: np.ndarray
    """Indices j of the support lines."""
    span: float
    twist_fixed: bool = False
    """The bearings hold w_y too."""

    @property
    def n_x(self) -> int:
        return self.x.size

    @property
    def n_dof(self) -> int:
        return 3 * self.y.size * self.x.size

    def dof(self, girder, j, kind) -> np.ndarray:
        """Global DOF of (girder index 0 .. n-1, node j, kind 0 w / 1 w_x / 2 w_y)."""
        return 3 * (np.asarray(girder) * self.n_x + np.asarray(j)) + np.asarray(kind)

    @property
    def supported(self) -> np.ndarray:
        """DOFs held by the bearings: w of every girder at every support line (and
        w_y with ``twist_fixed``)."""
        g, j = np.meshgrid(np.arange(self.y.size), self.support_nodes, indexing="ij")
        held = [self.dof(g, j, _W).ravel()]
        if self.twist_fixed:
            held.append(self.dof(g, j, _WY).ravel())
        return np.sort(np.concatenate(held))


def deck_mesh(bridge: Bridge) -> DeckMesh:
    """The ``DeckMesh`` of a deck: the x mesh of ``line_girder(bridge)``, strip lines
    every ``transverse_every`` nodes plus the support lines and the last line."""
    line = line_girder(bridge)
    x = beam.mesh(line).nodes
    supports = np.array(line.supports)
    support_nodes = np.array([int(np.argmin(np.abs(x - s))) for s in supports])
    strips = set(range(0, x.size, bridge.girders.transverse_every)) | set(support_nodes.tolist()) \
        | {x.size - 1}
    strips = np.array(sorted(strips))
    xs = x[strips]
    edges = np.concatenate([[xs[0]], 0.5 * (xs[1:] + xs[:-1]), [xs[-1]]])
    width = np.diff(edges)
    return DeckMesh(x=x, y=girder_lines(bridge), strips=strips, strip_width=width,
                    support_nodes=support_nodes, span=float(bridge.span),
                    twist_fixed=bridge.girders.twist_fixed_at_supports)


def _torsion(rigidity: float, length: float) -> np.ndarray:
    return rigidity / length * np.array([[1.0, -1.0], [-1.0, 1.0]])


def assemble(bridge: Bridge, mesh: DeckMesh | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and mass matrices (n_dof x n_dof, dense) of the unsupported grillage."""
    mesh = deck_mesh(bridge) if mesh is None else mesh
    deck = bridge.girders
    n = mesh.n_dof
    k = np.zeros((n, n))
    m = np.zeros((n, n))
    lengths = np.diff(mesh.x)
    for g in range(mesh.y.size):
        for e, le in enumerate(lengths):
            kb, mb = beam.element_matrices(deck.flexural_rigidity,
                                           deck.mass_per_length, le)
            bend = mesh.dof(g, [e, e, e + 1, e + 1], [_W, _WX, _W, _WX])
            k[np.ix_(bend, bend)] += kb
            m[np.ix_(bend, bend)] += mb
            twist = mesh.dof(g, [e, e + 1], _WY)
            if deck.torsional_rigidity > 0:
                k[np.ix_(twist, twist)] += _torsion(deck.torsional_rigidity, le)
            m[np.ix_(twist, twist)] += deck.torsional_inertia * le / 6.0 \
                * np.array([[2.0, 1.0], [1.0, 2.0]])
    for j, width in zip(mesh.strips, mesh.strip_width):
        ei = deck.slab_flexural_rigidity * width
        gj = deck.slab_torsional_rigidity * width
        for g in range(mesh.y.size - 1):
            if ei > 0:
                kb, _ = beam.element_matrices(ei, 0.0, deck.spacing)
                bend = mesh.dof([g, g, g + 1, g + 1], j, [_W, _WY, _W, _WY])
                k[np.ix_(bend, bend)] += kb
            if gj > 0:
                twist = mesh.dof([g, g + 1], j, _WX)
                k[np.ix_(twist, twist)] += _torsion(gj, deck.spacing)
    return k, m


def _free(k: np.ndarray, mesh: DeckMesh) -> np.ndarray:
    """DOFs left free by the bearings and resisted by some member."""
    free = np.setdiff1d(np.arange(mesh.n_dof), mesh.supported)
    return free[np.diag(k)[free] > 0.0]


@dataclass(frozen=True)
class DeckModes:
    """Modes of a grillage: angular frequencies [rad/s] and mass-normalised mode
    vectors over every DOF of the model (zero at the held DOFs)."""

    bridge: Bridge
    mesh: DeckMesh
    omega: np.ndarray
    """(N,) omega_n [rad/s], ascending."""
    nodal: np.ndarray
    """(n_dof, N) mode vectors, phi_n^T M phi_n = 1 with the full M."""

    @property
    def n_modes(self) -> int:
        return self.omega.size

    @property
    def span(self) -> float:
        return self.mesh.span

    @property
    def damping_ratio(self) -> float:
        return self.bridge.damping_ratio

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omega / (2.0 * np.pi)

    def lane_shapes(self, x, y) -> np.ndarray:
        """phi_n(x, y) [1/sqrt(kg)] along lane lines y [m] (broadcast with x [m]),
        shape broadcast(x, y).shape + (N,); zero off the deck (x outside 0 .. span)."""
        dofs, weights = lane_weights(self.mesh, x, y)
        return np.einsum("...k,...kn->...n", weights, self.nodal[dofs])

    def lane_slopes(self, x, y) -> np.ndarray:
        """d phi_n / dx (x, y) [1/(m sqrt(kg))], as ``lane_shapes``."""
        dofs, weights = lane_weights(self.mesh, x, y, derivative=True)
        return np.einsum("...k,...kn->...n", weights, self.nodal[dofs])

    def girder_deflections(self, j: int) -> np.ndarray:
        """(n, N) w of each girder at node line j for each mode."""
        g = np.arange(self.mesh.y.size)
        return self.nodal[self.mesh.dof(g, j, _W)]


def deck_modes(bridge: Bridge) -> DeckModes:
    """The lowest ``bridge.modes`` modes of the grillage (module docstring).
    Raises ValueError if the model has fewer free DOFs with mass."""
    mesh = deck_mesh(bridge)
    k, m = assemble(bridge, mesh)
    n_modes = bridge.modes
    free = _free(k, mesh)
    heavy = free[np.diag(m)[free] > 0.0]
    light = np.setdiff1d(free, heavy)
    if n_modes > heavy.size:
        raise ValueError(f"Bridge.modes = {n_modes}: the grillage has {heavy.size} free "
                         "DOFs with mass; use fewer modes or more elements")
    k_hh = k[np.ix_(heavy, heavy)]
    recovery = np.zeros((light.size, heavy.size))
    if light.size:                                   # massless DOFs: static condensation
        k_lh = k[np.ix_(light, heavy)]
        recovery = -scipy.linalg.solve(k[np.ix_(light, light)], k_lh, assume_a="pos")
        k_hh = k_hh + k_lh.T @ recovery
        k_hh = 0.5 * (k_hh + k_hh.T)
    w2, vec = scipy.linalg.eigh(k_hh, m[np.ix_(heavy, heavy)],
                                subset_by_index=[0, n_modes - 1])
    nodal = np.zeros((mesh.n_dof, n_modes))
    nodal[heavy] = vec
    nodal[light] = recovery @ vec
    w = nodal[0::3]
    big = np.abs(w) > 1e-3 * np.abs(w).max(axis=0)
    first = np.argmax(big, axis=0)
    nodal *= np.sign(w[first, np.arange(n_modes)])
    return DeckModes(bridge=bridge, mesh=mesh, omega=np.sqrt(np.maximum(w2, 0.0)), nodal=nodal)


def lane_weights(mesh: DeckMesh, x, y, derivative: bool = False):
    """(dofs, weights) of points (x, y) [m] (broadcast): a field u over the DOFs has
    the value sum_k weights[..., k] u[dofs[..., k]] at each point (its x-derivative
    with ``derivative``); 12 DOFs per point, the interpolation of the module
    docstring. Weights are zero off the deck (x outside 0 .. span). Raises
    ValueError for y outside the outer girders."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    ys = mesh.y
    s = ys[1] - ys[0]
    tol = 1e-9 * s
    if np.any((y < ys[0] - tol) | (y > ys[-1] + tol)):
        bad = float(y[(y < ys[0] - tol) | (y > ys[-1] + tol)].flat[0])
        raise ValueError(f"lane y = {bad:g} m: outside the outer girders, y = {ys[0]:g} .. "
                         f"{ys[-1]:g} m")
    a = np.clip(np.floor((y - ys[0]) / s).astype(int), 0, ys.size - 2)
    eta = np.clip((y - ys[a]) / s, 0.0, 1.0)
    h, _ = beam.hermite(eta, s)                                     # (..., 4) across y
    on, e, xi, le = beam.element_coordinates(x, mesh.span, mesh.n_x - 1, mesh.x)
    n, dn = beam.hermite(xi, le)                                    # (..., 4) along x
    lin = np.stack([1.0 - xi, xi], axis=-1)
    dlin = np.stack([-1.0 / le, 1.0 / le], axis=-1) * np.ones_like(lin)
    fx, fl = (dn, dlin) if derivative else (n, lin)
    dofs = np.empty(x.shape + (12,), dtype=int)
    weights = np.empty(x.shape + (12,))
    for side, g in enumerate((a, a + 1)):
        hw, ht = h[..., 2 * side], h[..., 2 * side + 1]
        o = 6 * side
        for k, (jj, kind) in enumerate(((e, _W), (e, _WX), (e + 1, _W), (e + 1, _WX))):
            dofs[..., o + k] = mesh.dof(g, jj, kind)
            weights[..., o + k] = hw * fx[..., k]
        for k, jj in enumerate((e, e + 1)):
            dofs[..., o + 4 + k] = mesh.dof(g, jj, _WY)
            weights[..., o + 4 + k] = ht * fl[..., k]
    weights *= on[..., None]
    return dofs, weights


@dataclass(frozen=True)
class DeckPoint:
    """A named point of the deck and the effects reported there."""

    name: str
    """``girder_<g>_midspan_<i>``, ``girder_<g>_support_<j>`` or ``lane_<k>_midspan_<i>``."""
    x: float
    """Position along the deck [m]."""
    y: float
    """Position across the deck [m] (the girder or lane line)."""
    girder: int | None
    """Girder number g (1 .. n); None for a point of a lane line."""
    effects: tuple
    """Effects at the point: deflection, moment, reaction."""


def response_points(bridge: Bridge) -> tuple:
    """Per girder: each midspan (deflection, moment) and each support (reaction; the
    moment too over an interior support), girder 1 first; then per lane line of
    ``bridge.lane_lines`` (k = 0, 1, ..) the deflection at each midspan."""
    line = line_girder(bridge)
    sup = line.supports
    points = []
    for g, y in enumerate(girder_lines(bridge), start=1):
        for i, x in enumerate(line.midspans):
            points.append(DeckPoint(f"girder_{g}_midspan_{i + 1}", x, float(y), g,
                                    ("deflection", "moment")))
        for j, x in enumerate(sup):
            effects = ("moment", "reaction") if 0 < j < len(sup) - 1 else ("reaction",)
            points.append(DeckPoint(f"girder_{g}_support_{j}", x, float(y), g, effects))
    for k, y in enumerate(bridge.lane_lines):
        for i, x in enumerate(line.midspans):
            points.append(DeckPoint(f"lane_{k}_midspan_{i + 1}", x, float(y), None,
                                    ("deflection",)))
    return tuple(points)


@dataclass(frozen=True)
class DeckEffects:
    """Linear operators of the load effects of a grillage and its modes.
    ``keys[k] = (point name, effect)``; arrays over effects are indexed by k."""

    points: tuple
    keys: tuple
    modes: DeckModes
    modal: np.ndarray
    """(n_effects, N) effect E_n of each mass-normalised mode."""
    adjoint: np.ndarray
    """(n_dof, n_effects) v: the influence of a unit downward load at (x, y) is
    -N(x, y) . v, plus the own term of a moment."""
    own_girder: np.ndarray
    """(n_effects,) girder index (0 .. n-1) whose element end force gives a moment
    (-1: none)."""
    own_element: np.ndarray
    own_dof: np.ndarray
    own_sign: np.ndarray

    def influence(self, x, y) -> np.ndarray:
        """G(x, y): each static effect of a unit downward force at (x, y) [m],
        broadcast(x, y).shape + (n_effects,); zero off the deck."""
        mesh = self.modes.mesh
        dofs, weights = lane_weights(mesh, x, y)
        g = -np.einsum("...k,...ke->...e", weights, self.adjoint[dofs])
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        on, e, xi, le = beam.element_coordinates(x, mesh.span, mesh.n_x - 1, mesh.x)
        n, _ = beam.hermite(xi, le)
        # the load's share on a girder is its across-deck weight H_w(eta) on that
        # girder; its own part of the end couple is that share times N[dof]
        ys = mesh.y
        s = ys[1] - ys[0]
        a = np.clip(np.floor((y - ys[0]) / s).astype(int), 0, ys.size - 2)
        eta = np.clip((y - ys[a]) / s, 0.0, 1.0)
        h, _ = beam.hermite(eta, s)
        share = np.where(self.own_girder == a[..., None], h[..., 0:1],
                         np.where(self.own_girder == a[..., None] + 1, h[..., 2:3], 0.0))
        mine = (e[..., None] == self.own_element) & (self.own_girder >= 0) & on[..., None]
        return g + np.where(mine, self.own_sign * share * n[..., self.own_dof], 0.0)

    def static(self, positions, lanes_y, forces) -> np.ndarray:
        """E_static (n_t, n_effects) of downward forces (n_t, n_w) [N] at positions
        (n_t, n_w) [m] on lane lines lanes_y (n_w,) [m]: the FE static response."""
        return np.einsum("tik,ti->tk", self.influence(positions, lanes_y), forces)

    def response(self, q, positions, lanes_y, forces, corrected: bool = True) -> np.ndarray:
        """E(t) (n_t, n_effects) from the modal coordinates q (n_t, N) and the
        forces on the deck: mode-acceleration (``corrected``) or plain modal sum."""
        modal = q @ self.modal.T
        if not corrected:
            return modal
        p = -np.einsum("tin,ti->tn", self.modes.lane_shapes(positions, lanes_y), forces)
        return self.static(positions, lanes_y, forces) \
            + (modal - (p / self.modes.omega**2) @ self.modal.T)


def deck_effects(modes: DeckModes) -> DeckEffects:
    """The load-effect operators of the grillage of ``modes`` at ``response_points``."""
    bridge, mesh = modes.bridge, modes.mesh
    deck = bridge.girders
    k, _ = assemble(bridge, mesh)
    free = _free(k, mesh)
    points = response_points(bridge)
    keys = tuple((p.name, e) for p in points for e in p.effects)
    n_eff = len(keys)
    functional = np.zeros((mesh.n_dof, n_eff))
    reaction_adjust = np.zeros((mesh.n_dof, n_eff))
    own_girder = np.full(n_eff, -1)
    own_element = np.full(n_eff, -1)
    own_dof = np.ones(n_eff, dtype=int)
    own_sign = np.zeros(n_eff)
    ne = mesh.n_x - 1
    lookup = {p.name: p for p in points}
    for c, (name, effect) in enumerate(keys):
        p = lookup[name]
        if p.girder is None:                        # a lane line: its interpolation
            dofs, weights = lane_weights(mesh, np.array(p.x), np.array(p.y))
            np.add.at(functional[:, c], dofs, weights)
            continue
        g = p.girder - 1
        j = int(np.argmin(np.abs(mesh.x - p.x)))
        if effect == "deflection":
            functional[mesh.dof(g, j, _W), c] = 1.0
        elif effect == "reaction":                  # K u - f at the held w
            d = int(mesh.dof(g, j, _W))
            functional[:, c] = k[d]
            reaction_adjust[d, c] = 1.0
        else:
            e, local, sign = (j, 1, -1.0) if j < ne else (j - 1, 3, 1.0)
            kb, _ = beam.element_matrices(deck.flexural_rigidity,
                                          deck.mass_per_length,
                                          mesh.x[e + 1] - mesh.x[e])
            bend = mesh.dof(g, [e, e, e + 1, e + 1], [_W, _WX, _W, _WX])
            functional[bend, c] = sign * kb[local]
            own_girder[c], own_element[c], own_dof[c], own_sign[c] = g, e, local, sign
    adjoint = np.zeros((mesh.n_dof, n_eff))
    factor = scipy.linalg.cho_factor(k[np.ix_(free, free)])
    adjoint[free] = scipy.linalg.cho_solve(factor, functional[free])
    adjoint -= reaction_adjust
    return DeckEffects(points=points, keys=keys, modes=modes,
                       modal=functional.T @ modes.nodal, adjoint=adjoint,
                       own_girder=own_girder, own_element=own_element, own_dof=own_dof,
                       own_sign=own_sign)


@dataclass(frozen=True)
class LaneBasis:
    """The deck's modes as the wheels of a crossing see them, each wheel on its lane
    line: the interface of ``modal.ModalBasis`` (``span``, ``elements``, ``omega``,
    ``damping_ratio``, ``n_modes``, ``frequencies_hz``, ``shapes``, ``slopes``,
    ``static_deflection``).
    ``shapes(x)`` of positions x (..., n_w), the wheels on the last axis, gives wheel
    i's shapes along ``wheel_y[i]``; positions whose last axis is not the wheels'
    (a midspan) are taken on the first wheel's lane line."""

    modes: DeckModes
    wheel_y: np.ndarray
    """(n_w,) lane line y [m] of each wheel."""

    @property
    def span(self) -> float:
        return self.modes.span

    @property
    def elements(self) -> int:
        return self.modes.mesh.n_x - 1

    @property
    def nodes(self) -> np.ndarray:
        return self.modes.mesh.x

    @property
    def omega(self) -> np.ndarray:
        return self.modes.omega

    @property
    def damping_ratio(self) -> float:
        return self.modes.damping_ratio

    @property
    def n_modes(self) -> int:
        return self.modes.n_modes

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.modes.frequencies_hz

    def lines(self, x) -> np.ndarray:
        """The lane line y [m] of each of the positions x."""
        x = np.asarray(x, dtype=float)
        if x.ndim and x.shape[-1] == self.wheel_y.size:
            return self.wheel_y
        return self.wheel_y[0]

    def shapes(self, x) -> np.ndarray:
        """phi_n at the positions x [m] on their lane lines, x.shape + (N,)."""
        return self.modes.lane_shapes(x, self.lines(x))

    def slopes(self, x) -> np.ndarray:
        """d phi_n / dx at the positions x [m] on their lane lines, x.shape + (N,)."""
        return self.modes.lane_slopes(x, self.lines(x))

    static_deflection = ModalBasis.static_deflection


def lane_basis(bridge: Bridge) -> LaneBasis:
    """The ``LaneBasis`` of a deck bridge with every wheel on its first lane line
    (``on_wheel_lanes`` puts the wheels of a crossing on theirs)."""
    return LaneBasis(deck_modes(bridge), np.array(bridge.lane_lines[:1]))


def on_wheel_lanes(basis, bridge: Bridge, wheel_lanes):
    """``basis`` with the wheels on the lane lines of their lanes (a ``LaneBasis``;
    wheel_lanes (n_w,) lane numbers into ``bridge.lane_lines``); any other basis
    unchanged."""
    if not isinstance(basis, LaneBasis):
        return basis
    y = np.asarray(bridge.lane_lines, dtype=float)[np.asarray(wheel_lanes, dtype=int)]
    return replace(basis, wheel_y=y)


@dataclass(frozen=True)
class LaneEffects:
    """The deck's load effects as the wheels of a crossing load it: the interface of
    ``load_effects.LoadEffects`` (``points``, ``keys``, ``basis``, ``modal``,
    ``adjoint``, ``units``, ``influence``, ``static``, ``response``) with positions
    (..., n_w) on the wheels' lane lines (``basis.wheel_y``)."""

    deck: DeckEffects
    basis: LaneBasis

    @property
    def points(self) -> tuple:
        return self.deck.points

    @property
    def keys(self) -> tuple:
        return self.deck.keys

    @property
    def modal(self) -> np.ndarray:
        return self.deck.modal

    @property
    def adjoint(self) -> np.ndarray:
        return self.deck.adjoint

    @property
    def units(self) -> dict:
        return {f"{p}_{e}": EFFECT_UNITS[e] for p, e in self.keys}

    def influence(self, x) -> np.ndarray:
        """G of unit downward forces at positions x (..., n_w) on the wheels' lanes."""
        return self.deck.influence(x, self.basis.lines(x))

    def static(self, positions, forces) -> np.ndarray:
        return np.einsum("tik,ti->tk", self.influence(positions), forces)

    def response(self, q, positions, forces, corrected: bool = True) -> np.ndarray:
        """E(t) (n_t, n_effects), as ``DeckEffects.response`` on the wheels' lanes."""
        return self.deck.response(q, positions, self.basis.lines(positions), forces,
                                  corrected)


def lane_effects(basis: LaneBasis) -> LaneEffects:
    """The ``LaneEffects`` of the deck of ``basis`` at ``response_points``."""
    return LaneEffects(deck_effects(basis.modes), basis)
