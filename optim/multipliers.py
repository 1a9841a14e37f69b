"""An optimum's Lagrange multipliers, and carrying them onto another mesh.

IPOPT's answer at a local optimum includes the multipliers of the bounds (``lam_x``, one per
NLP variable, positive at an upper bound) and of the constraints (``lam_g``, one per row), in
the layout of :func:`quadgym.optim.transcription.build_nlp`. A re-solve on a finer mesh
(polishing) that starts from the primal optimum alone begins with a barrier parameter far from
the optimum's, pushes every variable off its bounds and may wander to another optimum; started
from the optimum's multipliers as well, an interior-point method can begin near convergence.

On a mesh of N intervals of widths h_k, a constraint or bound imposed at each Radau point
t_kj has a multiplier that approximates a continuous multiplier density times the point's
quadrature weight, lambda_kj ~ h_k B_j lambda(t_kj) (the discrete Lagrangian sum_kj lambda_kj g_kj
is the quadrature of the integral of lambda(t) g(t)). The collocation defects
X C - h_k f (Eq 6 at the Radau points, :mod:`quadgym.optim.transcription`) already carry h_k,
so their multipliers approximate B_j times the costate. :func:`carry` therefore divides each
point-wise multiplier by its weight, interpolates the density linearly in t', and multiplies
by the weights of the new mesh. Multipliers of stride-wide rows (periodicity Eq 11,
continuity Eq 12, symmetry Eq 16), of the footfall bounds and of the states at t' = 0 and
t' = 1 (where the endpoint bounds Eq 13-15 act) are carried unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadgym.optim.collocated_stride import CollocatedStride
from quadgym.optim.transcription import NLPStructure, build_nlp

__all__ = ["Multipliers", "carry", "same_form"]

#: Constraint blocks with one row per stride rather than per collocation point.
_STRIDE_WIDE = ("periodic", "continuity", "symmetry")

#: What two NLP structures must share for multipliers to carry between them: only the mesh
#: may differ.
_FORM = ("degree", "complementarity", "relaxed")


@dataclass(frozen=True)
class Multipliers:
    """IPOPT's multipliers at a solved stride, in the NLP layout of its structure.

    Attributes:
        bounds: lam_x, one per NLP variable (X, U, f flattened as ``Transcription.pack``).
        constraints: lam_g, one per constraint row (the blocks of ``Transcription``).
    """

    bounds: np.ndarray
    constraints: np.ndarray

    def check(self, structure: NLPStructure) -> None:
        """Raise ValueError unless these multipliers have ``structure``'s sizes."""
        nlp = build_nlp(structure).nlp
        sizes = (nlp["x"].numel(), nlp["g"].numel())
        if (self.bounds.size, self.constraints.size) != sizes:
            raise ValueError(
                f"multipliers of sizes ({self.bounds.size}, {self.constraints.size}) do not "
                f"belong to an NLP of {structure} (sizes {sizes})"
            )


def same_form(a: NLPStructure, b: NLPStructure) -> bool:
    """Whether ``a`` and ``b`` impose the same constraints (collocation degree, complementarity
    handling, relaxation), so that :func:`carry` takes multipliers from one to the other."""
    return all(getattr(a, name) == getattr(b, name) for name in _FORM)


def _point_weights(stride: CollocatedStride) -> np.ndarray:
    """(N d,) quadrature weight h_k B_j of each Radau point [T]."""
    return np.outer(stride.widths, stride.scheme.weights).ravel()


def carry(
    multipliers: Multipliers,
    source: CollocatedStride,
    source_structure: NLPStructure,
    target: CollocatedStride,
    target_structure: NLPStructure,
) -> Multipliers:
    """``multipliers`` of the optimum ``source`` carried onto ``target``'s mesh (see the module
    docstring). Both structures must impose the same constraints (:func:`same_form`); only the
    mesh may differ.

    Args:
        multipliers: IPOPT's multipliers at ``source``, in the layout of ``source_structure``.
        source, source_structure: the optimum's collocated stride and its NLP structure.
        target, target_structure: the stride on the new mesh (its times place the carried
            densities) and the NLP structure of that mesh.

    Returns:
        The multipliers in the layout of ``target_structure``, to start IPOPT from.

    Raises:
        ValueError: if the two structures differ in anything but their mesh, or if
            ``multipliers`` do not fit ``source_structure``.
    """
    for name in _FORM:
        if getattr(source_structure, name) != getattr(target_structure, name):
            raise ValueError(
                f"multipliers carry between meshes of one NLP form; {name} differs: "
                f"{getattr(source_structure, name)!r} != {getattr(target_structure, name)!r}"
            )
    multipliers.check(source_structure)
    old, new = build_nlp(source_structure), build_nlp(target_structure)
    t_old, t_new = source.control_times, target.control_times
    w_old, w_new = _point_weights(source), _point_weights(target)
    b_old = np.tile(source.scheme.weights, source.widths.size)
    b_new = np.tile(target.scheme.weights, target.widths.size)

    def per_point(values, weight_old, weight_new, points=slice(None)):
        """Multipliers at the Radau points ``points`` of the old mesh, at those of the new."""
        density = values / weight_old[points]
        times, at = t_old[points], t_new[points]
        return np.array([np.interp(at, times, row) for row in density]) * weight_new[points]

    states, controls, footfalls = old.unpack(multipliers.bounds)
    carried_states = np.empty((states.shape[0], t_new.size + 1))
    carried_states[:, 1:-1] = per_point(states[:, 1:-1], w_old, w_new, slice(None, -1))
    carried_states[:, [0, -1]] = states[:, [0, -1]]
    bounds = new.pack(carried_states, per_point(controls, w_old, w_new), footfalls)

    constraints = np.zeros(new.constraint_bounds()[0].size)
    for name, (rows_old, _, _) in old.constraint_blocks.items():
        rows_new = new.constraint_blocks[name][0]
        values = multipliers.constraints[rows_old]
        if name in _STRIDE_WIDE:
            constraints[rows_new] = values
            continue
        block = values.reshape((-1, t_old.size), order="F")
        weights = (b_old, b_new) if name == "collocation" else (w_old, w_new)
        constraints[rows_new] = per_point(block, *weights).ravel(order="F")
    return Multipliers(bounds, constraints)
