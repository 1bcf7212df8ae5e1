"""Modal basis of the bridge: a beam (one span or continuous) or imported modes.

Mass-normalised modes phi_n (phi_n^T M phi_n = 1), evaluated anywhere on the deck
with the Hermite shape functions of the element the point lies in (nodal values
and slopes), zero off the deck. Each mode of the simply supported span is signed so
that its slope at x = 0 is positive, like sin(n pi x / L); of other bridges so that
its first clearly non-zero nodal deflection from the left is positive.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from . import beam, modes_file
from .params import Bridge

__all__ = ["ModalBasis", "imported_basis", "modal_basis"]


@dataclass(frozen=True)
class ModalBasis:
    """Modes of a beam: angular frequencies [rad/s] and nodal mode vectors."""

    span: float
    """Span L [m]."""
    elements: int
    """Number of equal Hermite elements of the beam."""
    omega: np.ndarray
    """Angular frequencies omega_n [rad/s], ascending."""
    damping_ratio: float | np.ndarray
    """Modal damping ratio zeta of every mode, or (N,) one per mode (damping
    2 zeta omega_n) [-]."""
    nodal: np.ndarray
    """(2 (elements + 1), N) nodal values [w, w'] of each mass-normalised mode."""
    nodes: np.ndarray | None = None
    """(elements + 1,) node positions [m] from 0 to span; None: equal elements of
    span / elements (the simply supported span)."""

    @property
    def n_modes(self) -> int:
        return self.omega.size

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omega / (2 * np.pi)

    def _evaluate(self, x, derivative: bool) -> np.ndarray:
        return beam.hermite_interpolate(self.nodal, x, self.span, self.elements, self.nodes,
                                derivative)

    def shapes(self, x) -> np.ndarray:
        """phi_n(x) [1/sqrt(kg)], shape x.shape + (N,); zero off the span."""
        return self._evaluate(x, derivative=False)

    def slopes(self, x) -> np.ndarray:
        """d phi_n / dx [1/(m sqrt(kg))], shape x.shape + (N,); zero off the span."""
        return self._evaluate(x, derivative=True)

    def static_deflection(self, x, positions, forces) -> np.ndarray:
        """Quasi-static deflection w(x) [m, up positive] of the truncated modal model
        under downward point forces [N] at the given positions."""
        q = -(self.shapes(positions) * np.asarray(forces)[..., None]).sum(axis=-2) \
            / self.omega**2
        return (self.shapes(x) * q[..., None, :]).sum(axis=-1)


def modal_basis(bridge: Bridge) -> ModalBasis:
    """Lowest ``bridge.modes`` modes from the consistent-mass eigenproblem (or the
    statically condensed one if ``bridge.condense_rotations``) of the beam on
    ``beam.mesh(bridge)``, or those of ``bridge.modes_file``; of a deck
    (``bridge.girders``) the grillage's ``grillage.LaneBasis``, its wheels on the
    first lane line until ``grillage.on_wheel_lanes`` puts them on theirs."""
    if bridge.modes_file is not None:
        return imported_basis(bridge)
    if bridge.girders is not None:
        from .grillage import lane_basis          # deferred: the grillage imports this module
        return lane_basis(bridge)
    beam_mesh = beam.mesh(bridge)
    k, m = beam.assemble_mesh(beam_mesh)
    free = beam.free_dofs(beam_mesh)
    n_full = k.shape[0]
    nodal = np.zeros((n_full, bridge.modes))
    if bridge.condense_rotations:
        translational = free[free % 2 == 0]
        rotational = free[free % 2 == 1]
        k_hat, m_hat, recovery = beam.condense_rotations(k, m, translational, rotational)
        w2, vec = scipy.linalg.eigh(k_hat, m_hat, subset_by_index=[0, bridge.modes - 1])
        nodal[translational] = vec
        nodal[rotational] = recovery @ vec
    else:
        kf, mf = k[np.ix_(free, free)], m[np.ix_(free, free)]
        w2, vec = scipy.linalg.eigh(kf, mf, subset_by_index=[0, bridge.modes - 1])
        nodal[free] = vec
    if beam_mesh.uniform:
        nodal *= np.sign(nodal[1])                      # slope at x = 0 positive
    else:
        nodal *= _left_sign(nodal[0::2])
    return ModalBasis(span=bridge.span, elements=bridge.elements,
                      omega=np.sqrt(w2), damping_ratio=bridge.damping_ratio,
                      nodal=nodal, nodes=None if beam_mesh.uniform else beam_mesh.nodes)


def _left_sign(w: np.ndarray) -> np.ndarray:
    """(N,) signs making each column's first nodal value above 1e-3 of its largest
    magnitude positive."""
    big = np.abs(w) > 1e-3 * np.abs(w).max(axis=0)
    first = np.argmax(big, axis=0)
    return np.sign(w[first, np.arange(w.shape[1])])


def imported_basis(bridge: Bridge) -> ModalBasis:
    """The ModalBasis of ``bridge.modes_file`` (lowest ``bridge.modes`` modes):
    nodes at the file's x, Hermite interpolation of its shapes and slopes (see
    ``modes_file``)."""
    data = modes_file.read_modes(bridge.modes_file, bridge)
    n = bridge.modes
    nodal = np.empty((2 * data.x.size, n))
    nodal[0::2], nodal[1::2] = data.shapes[:, :n], data.slopes[:, :n]
    return ModalBasis(span=bridge.span, elements=data.x.size - 1,
                      omega=data.omega[:n], damping_ratio=data.damping_ratio[:n],
                      nodal=nodal, nodes=data.x)
