"""Load effects at named points: deflections, bending moments, support reactions.

Output points of a beam bridge (``output_points``): ``midspan_<i>`` (deflection and
moment, i = 1 .. spans), ``support_<j>`` (reaction, j = 0 .. spans, left to right;
also the moment over an interior support and at a fixed end). SI units; w up
positive, moments sagging positive (a hogging moment over a pier is negative),
reactions positive upward, forces F_i positive down (docs/physics.md, section 8.1).

Each effect E is linear in the FE state. Static: for the loads F_i at x_i,
E_static = sum_i F_i G(x_i) with G the influence line of E, evaluated exactly from
the full static flexibility of the FE girder: G(x) = -N(x) . v (Hermite shape
functions N of the element x lies in, v = K_ff^-1 c the adjoint of E's functional
c, Mueller-Breslau), plus, for a moment, the load's own term in the element the
section is taken from. Moments and reactions come from the element end forces
s_e = k_e u_e - f_e (exact nodal forces of Hermite elements for point loads), not
from second derivatives of a truncated series.

Dynamic (mode-acceleration method, docs/physics.md, section 8.1): with the modal load
p_n = -sum_i phi_n(x_i) F_i,

    E(t) = E_static(F(t)) + sum_n E_n (q_n - p_n / omega_n^2)

where E_n = c . phi_n is the elastic effect of mode n (its deflection, its end
moment k_e phi_e = EI phi_n'' at the node, its support force K phi_n). The
quasi-static part is exact whatever the number of
modes; the modes carry only the dynamic remainder, which converges like the
deflection. ``corrected=False`` gives the plain modal sum sum_n E_n q_n.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from . import beam, modes_file
from .modal import ModalBasis
from .params import Bridge
from .results import Result

__all__ = ["EFFECT_UNITS", "LoadEffects", "OutputPoint", "crossing_load_effects", "effect_arrays",
           "effect_extremes", "girder_shares", "governing_impact_factor", "governing_ratio", "imported_load_effects", "load_effects",
           "output_points", "point_summary", "with_load_effects"]

EFFECT_UNITS = {"deflection": "m", "moment": "N m", "reaction": "N"}
"""The unit of each effect (SI)."""


@dataclass(frozen=True)
class OutputPoint:
    """A named place on the deck and the effects reported there."""

    name: str
    """``midspan_<i>`` or ``support_<j>``."""
    x: float
    """Position from the left end [m]."""
    effects: tuple
    """Effects at the point, from ``EFFECT_UNITS``."""


def output_points(bridge: Bridge) -> tuple:
    """Each midspan (deflection, moment) and each support (reaction; moment too
    over an interior support or at a fixed end), left to right; of a deck
    (``bridge.girders``) the girders' and lane lines' ``grillage.response_points``."""
    if bridge.girders is not None:
        from .grillage import response_points     # deferred: the grillage imports this module
        return response_points(bridge)
    points = [OutputPoint(f"midspan_{i + 1}", x, ("deflection", "moment"))
              for i, x in enumerate(bridge.midspans)]
    sup = bridge.supports
    for j, x in enumerate(sup):
        interior = 0 < j < len(sup) - 1
        fixed = (j == 0 and bridge.end_supports[0] == "fixed") or \
            (j == len(sup) - 1 and bridge.end_supports[1] == "fixed")
        effects = ("moment", "reaction") if interior or fixed else ("reaction",)
        points.append(OutputPoint(f"support_{j}", x, effects))
    return tuple(points)


@dataclass(frozen=True)
class LoadEffects:
    """Linear operators of the load effects of a beam bridge and a modal basis on
    the same mesh. ``keys[k] = (point name, effect)``; arrays over effects are
    indexed by k."""

    points: tuple
    keys: tuple
    basis: ModalBasis
    modal: np.ndarray
    """(n_effects, N) elastic effect E_n = c . phi_n of each mass-normalised mode."""
    adjoint: np.ndarray | None
    """(n_dof, n_effects) v: the static influence line is -N(x) . v (+ own term);
    None for imported modes (no static flexibility: plain modal sums only)."""
    own_element: np.ndarray
    """(n_effects,) element whose end force gives a moment (-1: none)."""
    own_dof: np.ndarray
    """(n_effects,) local DOF 1 (left end) or 3 (right end) of that element."""
    own_sign: np.ndarray
    """(n_effects,) -1 (left end) or +1 (right end): moment = sign * end couple."""

    @property
    def units(self) -> dict:
        return {f"{p}_{e}": EFFECT_UNITS[e] for p, e in self.keys}

    def influence(self, x) -> np.ndarray:
        """G(x): each static effect of a unit downward force at x [m], x.shape +
        (n_effects,); zero for x off the deck. x may be a tuple of Python floats
        (the scalar path of ``beam.shape_functions_at``)."""
        b = self.basis
        g = -beam.hermite_interpolate(self.adjoint, x, b.span, b.elements, b.nodes)
        on, e, n = beam.shape_functions_at(x, b.span, b.elements, b.nodes)   # (..., 4)
        has = self.own_element >= 0
        mine = (e[..., None] == self.own_element) & has & on[..., None]
        own = n[..., self.own_dof]                          # (..., n_effects)
        # s_e = k_e u_e - f_e with f_e = -N (unit down): the load's own part of the
        # end couple is +N[dof]; the moment is sign * couple
        return g + np.where(mine, self.own_sign * own, 0.0)

    def static(self, positions, forces) -> np.ndarray:
        """E_static (n_t, n_effects) of forces (n_t, n_w) [N, down] at positions
        (n_t, n_w) [m]: the exact FE static response."""
        return np.einsum("tik,ti->tk", self.influence(positions), forces)

    def response(self, q, positions, forces, corrected: bool = True) -> np.ndarray:
        """E(t) (n_t, n_effects) from the modal coordinates q (n_t, N) and the
        forces on the deck: mode-acceleration (``corrected``) or plain modal sum."""
        modal = q @ self.modal.T
        if not corrected:
            return modal
        if self.adjoint is None:
            raise ValueError("load effects of imported modes (Bridge.modes_file): no "
                             "static flexibility for the correction; use corrected=False")
        p = -np.einsum("tin,ti->tn", self.basis.shapes(positions), forces)
        return self.static(positions, forces) + (modal - (p / self.basis.omega**2)
                                                 @ self.modal.T)


def _node_index(nodes: np.ndarray, x: float, span: float, name: str) -> int:
    k = int(np.argmin(np.abs(nodes - x)))
    if abs(nodes[k] - x) > 1e-9 * span:
        raise ValueError(f"load effects: {name} at x = {x:g} m is not a node of the mesh "
                         "(a single span needs an even Bridge.elements)")
    return k


def load_effects(bridge: Bridge, basis: ModalBasis) -> LoadEffects:
    """The load-effect operators of a beam bridge (its FE girder) and its modal
    basis (``modal.modal_basis(bridge)``); of a deck (``bridge.girders``) the
    grillage's ``grillage.LaneEffects`` at its girders' points, on the lanes of the
    basis's wheels."""
    if bridge.modes_file is not None:
        return imported_load_effects(bridge, basis)
    if bridge.girders is not None:
        from .grillage import lane_effects        # deferred: the grillage imports this module
        return lane_effects(basis)
    mesh = beam.mesh(bridge)
    k, m = beam.assemble_mesh(mesh)
    free = beam.free_dofs(mesh)
    nodes = mesh.nodes
    ne = mesh.elements
    points = output_points(bridge)
    keys = tuple((p.name, e) for p in points for e in p.effects)
    n_eff = len(keys)
    functional = np.zeros((mesh.n_dof, n_eff))         # c: E = c . u (+ own terms)
    own_element = np.full(n_eff, -1)
    own_dof = np.ones(n_eff, dtype=int)
    own_sign = np.zeros(n_eff)
    restrained = set(int(d) for d in mesh.restrained)
    reaction_adjust = np.zeros((mesh.n_dof, n_eff))
    for j, (name, effect) in enumerate(keys):
        x = next(p.x for p in points if p.name == name)
        node = _node_index(nodes, x, bridge.span, name)
        if effect == "deflection":
            functional[2 * node, j] = 1.0
        elif effect == "reaction":
            d = 2 * node
            assert d in restrained
            functional[:, j] = k[d]
            reaction_adjust[d, j] = 1.0                   # -f[d] = +N_d(x)
        else:                                            # moment from end forces
            e, local, sign = (node, 1, -1.0) if node < ne else (node - 1, 3, 1.0)
            ke, _ = beam.element_matrices(mesh.flexural_rigidity[e],
                                           mesh.mass_per_length[e], mesh.lengths[e])
            dofs = 2 * e + np.arange(4)
            functional[dofs, j] = sign * ke[local]
            own_element[j], own_dof[j], own_sign[j] = e, local, sign
    modal = functional.T @ basis.nodal
    adjoint = np.zeros((mesh.n_dof, n_eff))
    factor = scipy.linalg.cho_factor(k[np.ix_(free, free)])
    adjoint[free] = scipy.linalg.cho_solve(factor, functional[free])
    # a reaction's own term -f[d] = N_d(x): fold it into the adjoint as -delta_d, so
    # that -N(x) . v carries it
    adjoint -= reaction_adjust
    return LoadEffects(points=points, keys=keys, basis=basis, modal=modal,
                       adjoint=adjoint, own_element=own_element, own_dof=own_dof,
                       own_sign=own_sign)


def imported_load_effects(bridge: Bridge, basis: ModalBasis) -> LoadEffects:
    """Load effects of imported modes (``modes_file``): the deflection at each
    midspan from the shapes, and a moment wherever the file gives modal moments for
    a point named like ``output_points`` (``midspan_<i>``, ``support_<j>``); plain
    modal sums (``corrected=False``), since the file carries no static flexibility.
    Reactions are not available."""
    data = modes_file.read_modes(bridge.modes_file, bridge)
    n = basis.n_modes
    points, rows = [], []
    for p in output_points(bridge):
        effects = tuple(e for e in p.effects
                        if (e == "deflection") or (e == "moment" and p.name in data.moments))
        if not effects:
            continue
        points.append(OutputPoint(p.name, p.x, effects))
        for e in effects:
            rows.append(basis.shapes(np.array([p.x]))[0] if e == "deflection"
                        else data.moments[p.name][1][:n])
    keys = tuple((p.name, e) for p in points for e in p.effects)
    none = np.full(len(keys), -1)
    return LoadEffects(points=tuple(points), keys=keys, basis=basis, modal=np.array(rows),
                       adjoint=None, own_element=none, own_dof=np.ones(len(keys), dtype=int),
                       own_sign=np.zeros(len(keys)))


def effect_arrays(effects: LoadEffects, result, corrected: bool = True) -> dict:
    """Named histories ``<point>_<effect>`` [SI] of a Result with arrays q,
    ``<wheel>_position`` and ``<wheel>_force`` (every solver's result)."""
    wheels = list(result.info.get("wheel_names", ["front", "rear"]))
    positions = np.column_stack([result[f"{w}_position"] for w in wheels])
    forces = np.column_stack([result[f"{w}_force"] for w in wheels])
    values = effects.response(result["q"], positions, forces, corrected=corrected)
    return {f"{p}_{e}": values[:, j] for j, (p, e) in enumerate(effects.keys)}


def effect_extremes(history) -> tuple[float, float]:
    """(max, min) of an effect's history."""
    h = np.asarray(history)
    return float(h.max()), float(h.min())


def governing_ratio(d_max: float, d_min: float, s_max: float, s_min: float) -> float:
    """IM from the extremes of an effect: the dynamic extreme over the static
    extreme of the sign that governs the static effect (the larger magnitude: a
    sagging moment's max, a hogging moment's or a deflection's min), minus 1."""
    if abs(s_min) > abs(s_max):
        return d_min / s_min - 1.0
    return d_max / s_max - 1.0


def governing_impact_factor(dynamic, static) -> float:
    """IM of an effect from its dynamic and static histories (``governing_ratio``
    of their extremes)."""
    return governing_ratio(*effect_extremes(dynamic), *effect_extremes(static))


def girder_shares(effects, dynamic: dict, static: dict) -> dict:
    """{(point name, effect): (share, static_share)} of the points of a deck's
    girders (points with a ``girder``): the girder's part of the sum over all
    girders at the same place (``girder_<g>_<place>``) at the instant that sum is
    at its governing extreme (the sign of the static sum's larger magnitude, as
    ``governing_ratio``), of the run and of its static crossing. The shares of a
    place add up to 1; a girder working against the others has a negative one.
    Empty for a line bridge; points of a lane line have none."""
    places = {}
    for p in effects.points:
        if getattr(p, "girder", None) is None:          # a line bridge's, a lane's
            continue
        place = p.name.split("_", 2)[2]                  # girder_<g>_<place>
        for e in p.effects:
            places.setdefault((place, e), []).append(p.name)
    out = {}
    for (place, e), names in places.items():
        d_total = sum(np.asarray(dynamic[f"{n}_{e}"]) for n in names)
        s_total = sum(np.asarray(static[f"{n}_{e}"]) for n in names)
        s_max, s_min = effect_extremes(s_total)
        pick = np.argmin if abs(s_min) > abs(s_max) else np.argmax
        i, j = pick(d_total), pick(s_total)
        for n in names:
            share = dynamic[f"{n}_{e}"][i] / d_total[i] if d_total[i] else np.nan
            static_share = static[f"{n}_{e}"][j] / s_total[j] if s_total[j] else np.nan
            out[(n, e)] = (float(share), float(static_share))
    return out


def point_summary(effects: LoadEffects, dynamic: dict, static: dict) -> dict:
    """The ``points`` entry of summary.json: per point ``x_m`` (and on a deck
    ``y_m``) and per effect max, min, static_max, static_min [SI] and
    impact_factor, from ``effect_arrays`` of a run and of its static crossing; on
    a deck also ``share`` and ``static_share``, the girder's part of the total over
    the girders (``girder_shares``)."""
    shares = girder_shares(effects, dynamic, static)
    out = {}
    for p in effects.points:
        entry = {"x_m": float(p.x)}
        if hasattr(p, "y"):                              # a point of a deck
            entry["y_m"] = float(p.y)
        for e in p.effects:
            key = f"{p.name}_{e}"
            d_max, d_min = effect_extremes(dynamic[key])
            s_max, s_min = effect_extremes(static[key])
            entry[e] = {"max": d_max, "min": d_min, "static_max": s_max,
                        "static_min": s_min,
                        "impact_factor": governing_impact_factor(dynamic[key],
                                                                 static[key])}
            if (p.name, e) in shares:
                entry[e]["share"], entry[e]["static_share"] = shares[(p.name, e)]
        out[p.name] = entry
    return out


def with_load_effects(result, effects: LoadEffects, corrected: bool = True):
    """A copy of ``result`` (a ``results.Result``) with the ``effect_arrays`` added,
    each with its unit; the other arrays, units and info unchanged."""
    arrays = dict(result.arrays)
    units = dict(result.units)
    arrays.update(effect_arrays(effects, result, corrected=corrected))
    units.update(effects.units)
    info = dict(result.info, load_effects_corrected=corrected)
    return Result(result.t, arrays, units, success=result.success, status=result.status,
                  message=result.message, info=info)


def crossing_load_effects(crossing, result, static, corrected: bool = True):
    """(result, static, points) of a crossing: its run and its static crossing
    (``monolithic.static_crossing``) with the load-effect arrays added
    (``with_load_effects``), and the ``points`` entry of summary.json
    (``point_summary``). Imported modes: plain modal sums (no correction)."""
    effects = load_effects(crossing.scenario.bridge, crossing.basis)
    corrected = corrected and effects.adjoint is not None
    dyn = with_load_effects(result, effects, corrected)
    sta = with_load_effects(static, effects, corrected)
    names = [f"{p}_{e}" for p, e in effects.keys]
    points = point_summary(effects, {k: dyn[k] for k in names}, {k: sta[k] for k in names})
    return dyn, sta, points
