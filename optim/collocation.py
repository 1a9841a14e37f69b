"""Legendre-Gauss-Radau collocation on one mesh interval, and interpolation of its polynomials.

On an interval scaled to tau in [0, 1], the state is the Lagrange polynomial through
tau_0 = 0 and the d Radau points tau_1..tau_d (tau_d = 1); controls are collocated at
tau_1..tau_d. This is the scheme of GPOPS-II (the paper's tool) with a fixed degree, in the
form of CasADi's ``direct_collocation`` example.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np
from numpy.polynomial import Polynomial

__all__ = ["RadauScheme"]


def _basis_polynomial(nodes: np.ndarray, j: int) -> Polynomial:
    """The Lagrange basis polynomial that is 1 at ``nodes[j]`` and 0 at the other nodes."""
    others = np.delete(nodes, j)
    basis = Polynomial.fromroots(others) if others.size else Polynomial([1.0])
    return basis / basis(nodes[j])


def _lagrange_basis(nodes: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """(len(tau), len(nodes)) values of the Lagrange basis polynomials of ``nodes`` at ``tau``."""
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    out = np.ones((tau.size, nodes.size))
    for j, nj in enumerate(nodes):
        for r, nr in enumerate(nodes):
            if r != j:
                out[:, j] *= (tau - nr) / (nj - nr)
    return out


@dataclass(frozen=True)
class RadauScheme:
    """Collocation matrices of degree ``degree`` (CasADi's Radau points)."""

    degree: int = 3

    @cached_property
    def points(self) -> np.ndarray:
        """(d + 1,) tau_0 = 0 followed by the d Radau collocation points."""
        return np.append(0.0, ca.collocation_points(self.degree, "radau"))

    @cached_property
    def derivative(self) -> np.ndarray:
        """(d + 1, d) C[r, j] = dL_r/dtau at tau_j (j = 1..d): x'(tau_j) = sum_r C[r, j] x_r."""
        d = self.degree
        out = np.zeros((d + 1, d))
        for r in range(d + 1):
            out[r] = _basis_polynomial(self.points, r).deriv()(self.points[1:])
        return out

    @cached_property
    def weights(self) -> np.ndarray:
        """(d,) Radau quadrature weights B_j: integral_0^1 g dtau ~ sum_j B_j g(tau_j).

        Exact for polynomials of degree 2d - 2; the integral of the control basis polynomials.
        """
        nodes = self.points[1:]
        out = np.zeros(self.degree)
        for j in range(self.degree):
            integral = _basis_polynomial(nodes, j).integ()
            out[j] = integral(1.0) - integral(0.0)
        return out

    def state_basis(self, tau) -> np.ndarray:
        """(len(tau), d + 1) basis to evaluate the state polynomial at ``tau`` in [0, 1]."""
        return _lagrange_basis(self.points, tau)

    def control_basis(self, tau) -> np.ndarray:
        """(len(tau), d) basis of the control polynomial through tau_1..tau_d."""
        return _lagrange_basis(self.points[1:], tau)
