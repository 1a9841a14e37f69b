"""Discretisation error of a collocated stride (in the manner of GPOPS-II's mesh error).

On each mesh interval the dynamics are integrated accurately along the solution's own state
and control polynomials, and compared with the state polynomial itself:

    e_k = max_m max_s |x_s(t_k) + integral_{t_k}^{t_m} f(x(t), u(t)) dt - x_s(t_m)| / (1 + max|x_s|)

at test points t_m between the collocation points, with Gauss-Legendre quadrature of many
points. A mesh is converged when every e_k is below the mesh tolerance (paper: 1e-4).
"""

from __future__ import annotations

import numpy as np

from quadgym.optim.mesh import CollocatedStride
from quadgym.optim.transcription import NLPStructure, build_nlp

__all__ = ["discretisation_errors"]

_QUADRATURE = np.polynomial.legendre.leggauss(12)


def discretisation_errors(
    stride: CollocatedStride,
    structure: NLPStructure,
    parameters: np.ndarray,
    test_points: int | None = None,
) -> np.ndarray:
    """(N,) relative discretisation error estimate of each mesh interval."""
    transcription = build_nlp(structure)
    d = stride.degree
    m_test = test_points or d + 1
    tau_test = (np.polynomial.legendre.leggauss(m_test)[0] + 1) / 2  # in (0, 1)
    nodes, weights = _QUADRATURE
    edges = stride.interval_starts
    n = len(stride.widths)
    # Quadrature nodes for integral_0^{tau_m}: tau = tau_m (node + 1) / 2 on each interval.
    tau_q = tau_test[:, None] * (nodes[None, :] + 1) / 2  # (m, q)
    t_q = edges[:-1, None, None] + stride.widths[:, None, None] * tau_q[None]  # (n, m, q)
    flat = t_q.ravel()
    x = stride.sample_states(flat)
    u = stride.sample_controls(flat)
    point = transcription.functions["dynamics"].map(flat.size)
    scalars = parameters[:10]
    out = point(
        x,
        u,
        np.repeat(stride.footfalls[:, None], flat.size, axis=1),
        np.repeat(scalars[:, None], flat.size, axis=1),
    )
    rates = np.array(out[0]).reshape(-1, n, m_test, nodes.size)
    integral = np.einsum("snmq,q->snm", rates, weights) * (tau_test[None, None, :] / 2)
    integral *= stride.widths[None, :, None]
    t_test = edges[:-1, None] + stride.widths[:, None] * tau_test[None, :]
    x_start = stride.sample_states(edges[:-1])  # (s, n)
    x_test = stride.sample_states(t_test.ravel()).reshape(-1, n, m_test)
    scale = 1.0 + np.max(np.abs(stride.states), axis=1)
    error = np.abs(x_start[:, :, None] + integral - x_test) / scale[:, None, None]
    return error.max(axis=(0, 2))
