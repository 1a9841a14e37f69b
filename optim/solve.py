"""Solve one stride from one initial guess by the paper's continuation (Methods, "Implementation").

Stage 1 finds a feasible stride with Eq 21 imposed and no complementarity penalties
(c_2 = c_3 = 0); later stages add the penalties of Eq 25-27 with growing c_3 on finer meshes.
Each stage starts from the previous one's polynomials sampled on its own mesh; within a stage
the mesh may be redistributed to equalise the estimated discretisation error.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from optim.errors import discretisation_errors
from optim.guess import Guess
from optim.mesh import CollocatedStride, equidistribute
from optim.model import N_FORCES, N_STATES, PAIRS
from optim.transcription import Bounds, NLPStructure, build_nlp, control_rows
from quadgym.morphology import Condition, Morphology

__all__ = ["Stage", "SolverSettings", "StageReport", "StrideSolution", "solve_stride"]


@dataclass(frozen=True)
class Stage:
    """One continuation stage.

    Attributes:
        intervals: mesh intervals N.
        c2: weight of the p q penalty (Eq 26).
        c3: (c_3a, c_3b, c_3c), weights of s_a, s_b, s_c (Eq 25).
        complementarity: Eq 21 handling, see :class:`NLPStructure`.
        relaxed: whether Eq 22-24 are present (with their relaxation parameters).
        max_iter: IPOPT iteration limit for this stage.
        redistributions: mesh redistribution passes after the first solve of this stage.
    """

    intervals: int
    c2: float = 0.0
    c3: tuple[float, float, float] = (0.0, 0.0, 0.0)
    complementarity: str = "penalty"
    relaxed: bool = True
    max_iter: int = 1000
    redistributions: int = 0

    def structure(self, degree: int) -> NLPStructure:
        return NLPStructure(self.intervals, degree, self.complementarity, self.relaxed)


#: The paper's four stages (Methods): stage 1 with Eq 21 enforced and c_2 = c_3 = 0, then
#: c_2 = 1e-3 with c_3 = [100, 10, 10], then twice c_3 = [1000, 100, 100]; meshes grow between.
PAPER_STAGES = (
    Stage(16, complementarity="inequality", relaxed=False, max_iter=1500),
    Stage(24, 1e-3, (100.0, 10.0, 10.0), max_iter=500),
    Stage(32, 1e-3, (1000.0, 100.0, 100.0), max_iter=500),
    Stage(40, 1e-3, (1000.0, 100.0, 100.0), max_iter=500, redistributions=1),
)


@dataclass(frozen=True)
class SolverSettings:
    """Numerical settings of a solve.

    Attributes:
        stages: the continuation stages, in order.
        degree: Radau collocation points per mesh interval.
        bounds: variable bounds.
        tol: IPOPT convergence tolerance.
        ipopt: further IPOPT options, as (name, value) pairs.
    """

    stages: tuple[Stage, ...] = PAPER_STAGES
    degree: int = 3
    bounds: Bounds = field(default_factory=Bounds)
    tol: float = 1e-6
    ipopt: tuple[tuple[str, object], ...] = (("mu_strategy", "adaptive"),)


@dataclass
class StageReport:
    """What one IPOPT call did."""

    stage: int
    intervals: int
    status: str
    success: bool
    iterations: int
    seconds: float
    objective: float


@dataclass
class StrideSolution:
    """The final collocated stride and how it was reached."""

    stride: CollocatedStride
    structure: NLPStructure
    parameters: np.ndarray
    reports: list[StageReport]

    @property
    def success(self) -> bool:
        return self.reports[-1].success

    @property
    def iterations(self) -> int:
        return sum(r.iterations for r in self.reports)

    @property
    def seconds(self) -> float:
        return sum(r.seconds for r in self.reports)


def parameter_vector(morphology: Morphology, condition: Condition, stage: Stage,
                     widths: np.ndarray) -> np.ndarray:
    """NLP parameters: the model inputs, the cost weights of ``stage`` and the mesh widths."""
    return np.concatenate([
        [morphology.fore_mass, morphology.hind_leg_length, morphology.fore_leg_length,
         condition.t_hat(morphology), condition.stride_length,
         condition.force_rate_coefficient(morphology), stage.c2, *stage.c3],
        widths,
    ])


def _with_relaxation(stride: CollocatedStride, transcription, parameters) -> CollocatedStride:
    """Add s_a, s_b, s_c to an unrelaxed stride, set to the violation of Eq 22-24 (>= 0)."""
    relaxed_rows = control_rows(True)
    w = np.concatenate([stride.states.ravel(order="F"), stride.controls.ravel(order="F"),
                        stride.footfalls])
    raw = transcription.functions["complementarity"](w, parameters)
    reach, order, ventral = (np.array(v) for v in raw[:3])
    slack = np.vstack([np.maximum(-reach, 0), np.maximum(order, 0), np.maximum(-ventral, 0)])
    controls = np.zeros((relaxed_rows["s_c"].stop, stride.controls.shape[1]))
    controls[: stride.controls.shape[0]] = stride.controls
    controls[relaxed_rows["s_a"].start:] = slack
    return replace(stride, controls=controls)


def _resample(stride: CollocatedStride, widths: np.ndarray) -> CollocatedStride:
    """Sample ``stride``'s polynomials on a new mesh of the same degree."""
    target = CollocatedStride(widths, stride.degree, np.zeros((N_STATES, 0)),
                              np.zeros((0, 0)), stride.footfalls)
    states = stride.sample_states(target.state_times)
    controls = stride.sample_controls(target.control_times)
    return replace(target, states=states, controls=controls)


def _solve_on_mesh(stage_index, stage, stride, morphology, condition, settings):
    structure = stage.structure(settings.degree)
    transcription = build_nlp(structure)
    parameters = parameter_vector(morphology, condition, stage, stride.widths)
    if structure.relaxed and stride.controls.shape[0] < structure.n_controls:
        unrelaxed = build_nlp(replace(structure, relaxed=False, complementarity="penalty"))
        stride = _with_relaxation(stride, unrelaxed, parameters)
    lbw, ubw = transcription.variable_bounds(
        condition.stride_length, (morphology.hind_leg_length, morphology.fore_leg_length),
        settings.bounds)
    lbg, ubg = transcription.constraint_bounds()
    solver = transcription.solver(max_iter=stage.max_iter, tol=settings.tol,
                                  **dict(settings.ipopt))
    w0 = np.clip(transcription.pack(stride.states, stride.controls, stride.footfalls), lbw, ubw)
    start = time.perf_counter()
    result = solver(x0=w0, p=parameters, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg)
    seconds = time.perf_counter() - start
    stats = solver.stats()
    states, controls, footfalls = transcription.unpack(np.array(result["x"]))
    solved = replace(stride, states=states, controls=controls, footfalls=footfalls)
    report = StageReport(stage_index, stage.intervals, stats["return_status"],
                         bool(stats["success"]), int(stats["iter_count"]), seconds,
                         float(result["f"]))
    return solved, structure, parameters, report


def solve_stride(morphology: Morphology, condition: Condition, guess: Guess,
                 settings: SolverSettings | None = None) -> StrideSolution:
    """Run the continuation stages from ``guess``; stops early if a stage fails to converge."""
    settings = settings or SolverSettings()
    reports: list[StageReport] = []
    stride = None
    for i, stage in enumerate(settings.stages):
        widths = np.full(stage.intervals, 1.0 / stage.intervals)
        if stride is None:
            stride = guess.on_mesh(widths, settings.degree, stage.relaxed)
        else:
            stride = _resample(stride, widths)
        for _ in range(1 + stage.redistributions):
            stride, structure, parameters, report = _solve_on_mesh(
                i + 1, stage, stride, morphology, condition, settings)
            reports.append(report)
            if not report.success:
                return StrideSolution(stride, structure, parameters, reports)
            errors = discretisation_errors(stride, structure, parameters)
            widths = equidistribute(stride.widths, errors, settings.degree, stage.intervals)
            stride = _resample(stride, widths) if _ < stage.redistributions else stride
    return StrideSolution(stride, structure, parameters, reports)


# Names used by validation.
RELAXED_ROWS = control_rows(True)
N_PAIRS = len(PAIRS)
N_FORCES_ = N_FORCES
