"""Discretisation error of a collocated stride (in the manner of GPOPS-II's mesh error), and the
mesh that spreads it evenly.

On each mesh interval the dynamics are integrated accurately along the solution's own state
and control polynomials, and compared with the state polynomial itself:

    e_k = max_m max_s |x_s(t_k) + integral_{t_k}^{t_m} f(x(t), u(t)) dt - x_s(t_m)| / (1 + max|x_s|)

at test points t_m between the collocation points, with Gauss-Legendre quadrature of many
points. A mesh is converged when every e_k is below the mesh tolerance (paper: 1e-4).
:func:`equidistribute` turns the e_k into new mesh widths that equalise them.
"""

from __future__ import annotations

import numpy as np

from quadgym.optim.collocated_stride import CollocatedStride
from quadgym.optim.transcription import N_PARAMETERS, NLPStructure, build_nlp

__all__ = ["discretisation_errors", "equidistribute"]

_QUADRATURE = np.polynomial.legendre.leggauss(12)


def discretisation_errors(
    stride: CollocatedStride,
    structure: NLPStructure,
    parameters: np.ndarray,
    test_points: int | None = None,
) -> np.ndarray:
    """Relative discretisation error e_k of each mesh interval (the module docstring's formula).

    Args:
        stride: the collocated stride to judge.
        structure: the NLP structure it was solved in (its dynamics are Eq 6 of that NLP).
        parameters: the NLP parameter vector of its condition (morphology, speed, stride, cost
            coefficients, then the N mesh widths).
        test_points: test points per interval (default: the degree + 1, Gauss-Legendre).

    Returns:
        (N,) the largest error of any state at any test point of each interval, each state
        scaled by 1 + its largest magnitude over the stride (dimensionless).
    """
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
    scalars = parameters[:N_PARAMETERS]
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


def equidistribute(
    widths: np.ndarray, errors: np.ndarray, order: int, n_new: int, floor: float = 0.2
) -> np.ndarray:
    """New mesh widths that spread the discretisation error evenly over ``n_new`` intervals.

    The error density of interval k is taken as (e_k)^(1/(order+1)) / h_k (the error of a
    method of this order scales as h^(order+1)); it is floored at ``floor`` times its mean so
    that smooth stretches keep some resolution, and its cumulative integral is split evenly.

    Args:
        widths: (N,) current mesh widths [T], summing to 1.
        errors: (N,) discretisation error of each interval (:func:`discretisation_errors`).
        order: order of the collocation method (its degree for Radau collocation).
        n_new: number of intervals of the new mesh, >= 1.
        floor: least error density, as a fraction of its mean, in [0, 1].

    Returns:
        (n_new,) new mesh widths [T], summing to 1.
    """
    widths = np.asarray(widths, dtype=float)
    density = np.maximum(np.asarray(errors, dtype=float), 1e-16) ** (1.0 / (order + 1)) / widths
    density = np.maximum(density, floor * np.average(density, weights=widths))
    cumulative = np.concatenate([[0.0], np.cumsum(density * widths)])
    edges = np.concatenate([[0.0], np.cumsum(widths)])
    targets = np.linspace(0.0, cumulative[-1], n_new + 1)
    new_edges = np.interp(targets, cumulative, edges)
    new_edges[0], new_edges[-1] = 0.0, 1.0
    return np.diff(new_edges)
