"""Solve one stride from one initial guess by the paper's continuation (Methods, "Implementation").

Stage 1 finds a stride under no or weak complementarity penalties; later stages add the
penalties of Eq 25-27 with growing c_3. Each stage starts from the previous one's polynomials
sampled on its own mesh; within a stage the mesh may be redistributed to equalise the
estimated discretisation error.

The continuations by name (:data:`CONTINUATIONS`): ``fine-relaxed``, the default, solves every
stage on the final mesh (24 intervals) and imposes the relaxed Eq 22-24 in stage 1 under weak
penalties; ``fine`` is the same with the paper's stage 1 (c_2 = c_3 = 0, Eq 22-24 left out);
``coarse`` is ``fine`` with the first two stages on 8 intervals and the third on 16, as the
paper's growing meshes; ``coarse-redistributed`` is ``coarse`` with the third stage solved once
more on a mesh that equalises its error. Most random guesses leave the paper's stage 1 near one
and the same stride, and on coarse meshes they end in a few basins (docs: benchmarks, "Search
at held-out conditions"); the default's stage 1 ends near strides that satisfy Eq 22-24, and
every stage is on the final mesh.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, fields, replace

import numpy as np

from quadgym.checks import check_range
from quadgym.morphology import Condition, Morphology
from quadgym.optim.collocated_stride import CollocatedStride
from quadgym.optim.discretisation_error import discretisation_errors, equidistribute
from quadgym.optim.guess import Guess
from quadgym.optim.linear_solver import (
    DEFAULT_LINEAR_SOLVER,
    check_linear_solver,
    naming_options,
)
from quadgym.optim.multipliers import Multipliers, carry, same_form
from quadgym.optim.transcription import (
    Bounds,
    NLPStructure,
    StrideParameters,
    build_nlp,
    control_rows,
)

__all__ = [
    "COARSE_REDISTRIBUTED_STAGES",
    "COARSE_STAGES",
    "CONTINUATIONS",
    "DEFAULT_CONTINUATION",
    "FINE_RELAXED_STAGES",
    "FINE_STAGES",
    "Stage",
    "SolverSettings",
    "StageReport",
    "StrideSolution",
    "WARM_STAGES",
    "continuation",
    "refine",
    "solve_stride",
    "tighten",
]


@dataclass(frozen=True, repr=False)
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
        tol: IPOPT tolerance of this stage; ``None`` for the settings' ``tol``. Stages that
            only prepare the next need not converge tightly.
        retry_with_mumps: whether this stage, failing with another linear solver than MUMPS,
            is solved again with MUMPS before the run stops (:func:`solve_stride`). False ends
            the run at the first failure: from some random guesses such a MUMPS re-solve takes
            a hundred times the solve's time.

    The ``repr`` (which results stores are keyed by) leaves ``retry_with_mumps`` out where it
    is True, so that a stage that retries prints as stores hold it.
    """

    intervals: int
    c2: float = 0.0
    c3: tuple[float, float, float] = (0.0, 0.0, 0.0)
    complementarity: str = "penalty"
    relaxed: bool = True
    max_iter: int = 1000
    redistributions: int = 0
    tol: float | None = None
    retry_with_mumps: bool = True

    def __repr__(self) -> str:
        shown = [f.name for f in fields(self) if f.name != "retry_with_mumps"]
        if not self.retry_with_mumps:
            shown.append("retry_with_mumps")
        return f"Stage({', '.join(f'{name}={getattr(self, name)!r}' for name in shown)})"

    def structure(self, degree: int, extensible: bool = False) -> NLPStructure:
        """This stage's NLP structure with ``degree`` Radau points, for a rigid or an
        extensible trunk."""
        return NLPStructure(self.intervals, degree, self.complementarity, self.relaxed, extensible)


#: The paper's continuation (Methods) on the paper's growing meshes: a first stage without
#: complementarity penalties (c_2 = c_3 = 0), then c_2 = 1e-3 with c_3 = [100, 10, 10], then
#: twice c_3 = [1000, 100, 100], on 8, 8, 16 and 24 uniform intervals of 3 Radau points.
#: Departures (docs/deviations.md): stage 1 imposes Eq 21 through the cost (minimising p + q
#: with p - q fixed by Eq 20 puts one of them at zero) instead of as p q = 0, which is
#: degenerate for an interior-point solver; and the meshes are uniform, where the paper refines
#: them.
COARSE_STAGES = (
    Stage(8, complementarity="penalty", relaxed=False, max_iter=1500),
    Stage(8, 1e-3, (100.0, 10.0, 10.0), max_iter=500),
    Stage(16, 1e-3, (1000.0, 100.0, 100.0), max_iter=500),
    Stage(24, 1e-3, (1000.0, 100.0, 100.0), max_iter=500),
)
#: :data:`COARSE_STAGES` with stage 3's mesh redistributed once to equalise its estimated
#: discretisation error before stage 4.
COARSE_REDISTRIBUTED_STAGES = (
    *COARSE_STAGES[:2],
    replace(COARSE_STAGES[2], redistributions=1),
    COARSE_STAGES[3],
)
#: The same four stages, every one on the final mesh of 24 intervals.
FINE_STAGES = tuple(replace(stage, intervals=24) for stage in COARSE_STAGES)
#: :data:`FINE_STAGES` with a first stage that imposes the relaxed Eq 22-24 under weak
#: penalties, c_3 = [1, 0.1, 0.1] (c_2 = 0), instead of leaving them out, so that stage 1 ends
#: near strides that satisfy them rather than at one stride for most guesses. A guess whose
#: first stage fails is abandoned (``retry_with_mumps`` False).
FINE_RELAXED_STAGES = (
    replace(FINE_STAGES[0], relaxed=True, c3=(1.0, 0.1, 0.1), retry_with_mumps=False),
    *FINE_STAGES[1:],
)
#: The continuations by name (``--continuation``).
CONTINUATIONS = {
    "fine": FINE_STAGES,
    "fine-relaxed": FINE_RELAXED_STAGES,
    "coarse": COARSE_STAGES,
    "coarse-redistributed": COARSE_REDISTRIBUTED_STAGES,
}
#: The default continuation's name.
DEFAULT_CONTINUATION = "fine-relaxed"


def continuation(name: str) -> tuple[Stage, ...]:
    """The stages of the continuation ``name`` (a key of :data:`CONTINUATIONS`).

    Raises:
        ValueError: for an unknown name (the message lists the names).
    """
    if name not in CONTINUATIONS:
        raise ValueError(f"continuation must be one of {sorted(CONTINUATIONS)}, got {name!r}")
    return CONTINUATIONS[name]


#: Stages for a warm start (a guess that already has a footfall pattern, e.g. from a policy):
#: the default continuation without its first stage. Stage 1 (weak or no complementarity
#: penalties) exists to let a random guess find a footfall structure; from a good guess it
#: wanders off.
WARM_STAGES = FINE_RELAXED_STAGES[1:]


def _start_near_optimum(mu_init: float) -> tuple[tuple[str, object], ...]:
    """IPOPT options of a solve that starts from an optimum's primal and dual values: a
    monotone barrier from ``mu_init``, every push off the bounds at 1e-6."""
    return (
        ("warm_start_init_point", "yes"),
        ("mu_strategy", "monotone"),
        ("mu_init", mu_init),
        ("warm_start_bound_push", 1e-6),
        ("warm_start_bound_frac", 1e-6),
        ("warm_start_slack_bound_push", 1e-6),
        ("warm_start_mult_bound_push", 1e-6),
    )


@dataclass(frozen=True)
class SolverSettings:
    """Numerical settings of a solve.

    Attributes:
        stages: the continuation stages, in order.
        degree: Radau collocation points per mesh interval.
        bounds: variable bounds.
        tol: IPOPT convergence tolerance.
        ipopt: further IPOPT options, as (name, value) pairs. The default's
            ``("linear_solver", "qdldl")`` factorises with QDLDL (where its interface is
            built: :data:`quadgym.optim.linear_solver.DEFAULT_LINEAR_SOLVER`); without a
            ``linear_solver`` entry IPOPT factorises with MUMPS (:meth:`with_linear_solver`),
            on the approximate minimum degree ordering (``mumps_pivot_order`` 0) in place
            of the ordering MUMPS would choose itself.
        warm_start: IPOPT options added when a solve starts from the multipliers of a
            previous solve of the same NLP.
        carried_start: IPOPT options of a polishing re-solve that starts from an optimum's
            multipliers carried onto a finer mesh (:func:`refine`): a monotone barrier from
            mu = 1e-6 with every push off the bounds at 1e-6, so that the re-solve begins
            near the optimum instead of at IPOPT's default barrier (0.1), which first pushes
            every variable off its bounds and so takes many times the iterations (docs:
            benchmarks, "Design choices and the figures behind them").
        carry_multipliers: whether a stage on another mesh than the previous stage's (and a
            mesh redistribution) starts from the previous optimum's multipliers carried onto
            its mesh (:func:`quadgym.optim.multipliers.carry`), with the ``stage_start``
            options. False: from the resampled stride alone, at IPOPT's default start.
        stage_start: IPOPT options of such a stage: as ``carried_start`` but from mu = 1e-5,
            a decade above ``carried_start``'s barrier, which leaves the stage room to move
            off the previous stage's optimum, whose penalty weights or mesh it changes, while
            it still starts near that optimum rather than at IPOPT's default barrier (0.1).
    """

    stages: tuple[Stage, ...] = FINE_RELAXED_STAGES
    degree: int = 3
    bounds: Bounds = field(default_factory=Bounds)
    tol: float = 1e-6
    ipopt: tuple[tuple[str, object], ...] = (
        ("mu_strategy", "adaptive"),
        ("mumps_pivot_order", 0),
        *naming_options(DEFAULT_LINEAR_SOLVER),
    )
    warm_start: tuple[tuple[str, object], ...] = (
        ("warm_start_init_point", "yes"),
        ("mu_init", 1e-5),
        ("warm_start_bound_push", 1e-6),
        ("warm_start_mult_bound_push", 1e-6),
    )
    carried_start: tuple[tuple[str, object], ...] = _start_near_optimum(1e-6)
    carry_multipliers: bool = True
    stage_start: tuple[tuple[str, object], ...] = _start_near_optimum(1e-5)

    def structures(self, extensible: bool = False) -> tuple[NLPStructure, ...]:
        """Every NLP structure a solve with these settings builds (for a rigid or an extensible
        trunk), in stage order: each stage's, and before a relaxed stage that a stride without
        relaxation parameters enters (the first stage, or one after an unrelaxed stage) the
        unrelaxed one that gives them a start (``_with_relaxation``)."""
        found: list[NLPStructure] = []
        entering_relaxed = False  # a guess has no relaxation parameters
        for stage in self.stages:
            structure = stage.structure(self.degree, extensible)
            if structure.relaxed and not entering_relaxed:
                found.append(replace(structure, relaxed=False, complementarity="penalty"))
            found.append(structure)
            entering_relaxed = structure.relaxed
        return tuple(dict.fromkeys(found))

    def refine_structure(self, intervals: int, extensible: bool = False) -> NLPStructure:
        """The NLP structure of :func:`refine` on ``intervals`` mesh intervals."""
        return replace(self.stages[-1].structure(self.degree, extensible), intervals=intervals)

    def warm(self) -> SolverSettings:
        """These settings for a warm start: every stage but the first (see WARM_STAGES)."""
        return replace(self, stages=self.stages[1:])

    def with_mesh(self, intervals: tuple[int, ...]) -> SolverSettings:
        """These settings with the stages' mesh intervals replaced by ``intervals``."""
        if len(intervals) != len(self.stages):
            raise ValueError(
                f"mesh must give {len(self.stages)} interval counts, one per "
                f"stage, got {len(intervals)}"
            )
        for n in intervals:
            if not (isinstance(n, int) and 2 <= n <= 1000):
                raise ValueError(f"mesh intervals must be integers in [2, 1000], got {n!r}")
        return replace(
            self,
            stages=tuple(
                replace(st, intervals=n) for st, n in zip(self.stages, intervals, strict=True)
            ),
        )

    @property
    def linear_solver(self) -> str:
        """IPOPT's linear solver in these settings: one of
        :data:`quadgym.optim.linear_solver.LINEAR_SOLVERS` (``"mumps"`` unless ``ipopt`` names
        another)."""
        return dict(self.ipopt).get("linear_solver", "mumps")

    def with_linear_solver(self, name: str) -> SolverSettings:
        """These settings with IPOPT's linear solver ``name`` (see
        :mod:`quadgym.optim.linear_solver`; ``"mumps"`` is named by no option:
        :func:`~quadgym.optim.linear_solver.naming_options`)."""
        check_linear_solver(name, "linear solver")
        options = tuple((key, value) for key, value in self.ipopt if key != "linear_solver")
        return replace(self, ipopt=options + naming_options(name))


@dataclass
class StageReport:
    """What one IPOPT call did: its stage (1-based; the polishing re-solve is the stage after
    the last), mesh intervals, IPOPT's return status, iterations, seconds, objective, and the
    linear solver it factorised with (``"mumps"`` where a stored record names none)."""

    stage: int
    intervals: int
    status: str
    success: bool
    iterations: int
    seconds: float
    objective: float
    linear_solver: str = "mumps"


@dataclass
class StrideSolution:
    """The final collocated stride and how it was reached.

    ``multipliers``: IPOPT's multipliers of the last solve (for :func:`refine` to start from).
    """

    stride: CollocatedStride
    structure: NLPStructure
    parameters: np.ndarray
    reports: list[StageReport]
    multipliers: Multipliers | None = None

    @property
    def success(self) -> bool:
        return self.reports[-1].success

    @property
    def iterations(self) -> int:
        return sum(r.iterations for r in self.reports)

    @property
    def seconds(self) -> float:
        return sum(r.seconds for r in self.reports)


def parameter_vector(
    morphology: Morphology, condition: Condition, stage: Stage, widths: np.ndarray
) -> np.ndarray:
    """NLP parameters: the model inputs, the cost weights of ``stage`` and the mesh widths."""
    c3a, c3b, c3c = stage.c3
    scalars = StrideParameters(
        fore_mass=morphology.fore_mass,
        hind_leg_length=morphology.hind_leg_length,
        fore_leg_length=morphology.fore_leg_length,
        t_hat=condition.t_hat(morphology),
        stride_length=condition.stride_length,
        c1=condition.force_rate_coefficient(morphology),
        c2=stage.c2,
        c3a=c3a,
        c3b=c3b,
        c3c=c3c,
        trunk_stiffness=morphology.trunk.stiffness,
    )
    return np.concatenate([scalars, widths])


def _with_relaxation(stride: CollocatedStride, transcription, parameters) -> CollocatedStride:
    """Add s_a, s_b, s_c to an unrelaxed stride, set to the violation of Eq 22-24 (>= 0; Eq 23
    with its hand-over term, deviation 13)."""
    relaxed_rows = control_rows(True, transcription.structure.extensible)
    w = transcription.pack(stride.states, stride.controls, stride.footfalls)
    raw = transcription.complementarity(w, parameters)
    slack = np.vstack(
        [
            np.maximum(-raw["reach"], 0),
            np.maximum(raw["order"] + raw["handover"], 0),  # deviation 13
            np.maximum(-raw["ventral"], 0),
        ]
    )
    controls = np.zeros((relaxed_rows["s_c"].stop, stride.controls.shape[1]))
    controls[: stride.controls.shape[0]] = stride.controls
    controls[relaxed_rows["s_a"].start :] = slack
    return replace(stride, controls=controls)


def _resample(stride: CollocatedStride, widths: np.ndarray) -> CollocatedStride:
    """Sample ``stride``'s polynomials on a new mesh of the same degree."""
    return CollocatedStride.from_samples(
        widths, stride.degree, stride.footfalls, stride.sample_states, stride.sample_controls
    )


@dataclass
class _Iterate:
    """A stride with the multipliers of the solve that produced it (for warm starts).

    ``parameters``: the NLP parameters it was solved with; None for a start no solve made.
    """

    stride: CollocatedStride
    structure: NLPStructure
    parameters: np.ndarray | None
    lam_x: np.ndarray | None = None
    lam_g: np.ndarray | None = None

    @property
    def multipliers(self) -> Multipliers | None:
        return None if self.lam_x is None else Multipliers(self.lam_x, self.lam_g)

    def solution(self, reports: list[StageReport]) -> StrideSolution:
        """This iterate as the result of a solve that made ``reports``."""
        return StrideSolution(
            self.stride, self.structure, self.parameters, reports, self.multipliers
        )


def _carried_start(
    multipliers: Multipliers,
    source: CollocatedStride,
    source_structure: NLPStructure,
    target: CollocatedStride,
    target_structure: NLPStructure,
) -> _Iterate:
    """A start on ``target``'s mesh: the stride ``target`` (``source`` resampled) with the
    multipliers of the optimum ``source`` carried onto it."""
    carried = carry(multipliers, source, source_structure, target, target_structure)
    return _Iterate(target, target_structure, None, carried.bounds, carried.constraints)


def _solve_on_mesh(
    stage_index: int,
    stage: Stage,
    stride: CollocatedStride,
    morphology: Morphology,
    condition: Condition,
    settings: SolverSettings,
    warm: _Iterate | None = None,
    fix_footfalls: bool = False,
    warm_options: tuple[tuple[str, object], ...] | None = None,
) -> tuple[_Iterate, StageReport]:
    """One IPOPT solve of ``stage`` from ``stride``.

    With ``warm`` from a solve of the same NLP structure, its multipliers start IPOPT near the
    previous optimum (warm_start_init_point), which saves most iterations after a small mesh
    change or a change of penalty weights; ``warm_options`` replaces the settings'
    ``warm_start`` options for it. ``fix_footfalls`` holds the footfall positions at the
    starting stride's.
    """
    structure = stage.structure(settings.degree, morphology.trunk.extensible)
    transcription = build_nlp(structure)
    parameters = parameter_vector(morphology, condition, stage, stride.widths)
    if structure.relaxed and stride.controls.shape[0] < structure.n_controls:
        unrelaxed = build_nlp(replace(structure, relaxed=False, complementarity="penalty"))
        stride = _with_relaxation(stride, unrelaxed, parameters)
    lbw, ubw = transcription.variable_bounds(
        condition.stride_length,
        (morphology.hind_leg_length, morphology.fore_leg_length),
        settings.bounds,
        morphology.trunk,
    )
    if fix_footfalls:
        feet = slice(lbw.size - 4, lbw.size)
        lbw[feet] = ubw[feet] = np.clip(stride.footfalls, lbw[feet], ubw[feet])
    lbg, ubg = transcription.constraint_bounds()
    options = {"max_iter": stage.max_iter, "tol": stage.tol or settings.tol, **dict(settings.ipopt)}
    kwargs = {}
    if warm is not None and warm.structure == structure and warm.lam_x is not None:
        options |= dict(settings.warm_start if warm_options is None else warm_options)
        kwargs = {"lam_x0": warm.lam_x, "lam_g0": warm.lam_g}
    solver = transcription.solver(**options)
    w0 = np.clip(transcription.pack(stride.states, stride.controls, stride.footfalls), lbw, ubw)
    start = time.perf_counter()
    result = solver(x0=w0, p=parameters, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg, **kwargs)
    seconds = time.perf_counter() - start
    stats = solver.stats()
    states, controls, footfalls = transcription.unpack(np.array(result["x"]))
    solved = replace(stride, states=states, controls=controls, footfalls=footfalls)
    report = StageReport(
        stage_index,
        stage.intervals,
        stats["return_status"],
        bool(stats["success"]),
        int(stats["iter_count"]),
        seconds,
        float(result["f"]),
        settings.linear_solver,
    )
    return _Iterate(
        solved,
        structure,
        parameters,
        np.array(result["lam_x"]).ravel(),
        np.array(result["lam_g"]).ravel(),
    ), report


def solve_stride(
    morphology: Morphology,
    condition: Condition,
    guess: Guess,
    settings: SolverSettings | None = None,
) -> StrideSolution:
    """Run the continuation stages from ``guess``; stops early if a stage fails to converge.

    Between stages the stride is resampled onto the next stage's uniform mesh; a stage with
    ``redistributions`` then moves its mesh points to equalise the discretisation error
    (:func:`quadgym.optim.discretisation_error.equidistribute`) and solves again. A stage of
    the previous stage's NLP starts from its multipliers (the settings' ``warm_start``); one
    on another mesh of the same NLP form, from its multipliers carried onto the new mesh
    (``carry_multipliers``). A stage that fails with another linear solver than MUMPS is solved
    again from the same start with MUMPS where the stage's ``retry_with_mumps`` says so (both
    calls reported), before the run stops: QDLDL's factorisations without pivoting can lose
    accuracy from a random start where MUMPS's do not.
    """
    settings = settings or SolverSettings()
    mumps = settings.with_linear_solver("mumps")
    reports: list[StageReport] = []
    current: _Iterate | None = None
    extensible = morphology.trunk.extensible
    for index, stage in enumerate(settings.stages, start=1):
        structure = stage.structure(settings.degree, extensible)
        if current is None:
            widths = np.full(stage.intervals, 1.0 / stage.intervals)
            stride = guess.on_mesh(widths, settings.degree, stage.relaxed, extensible)
        elif current.structure == structure:
            stride = current.stride  # same NLP: keep the mesh and warm-start
        else:
            stride = _resample(current.stride, np.full(stage.intervals, 1.0 / stage.intervals))
        for redistribution in range(stage.redistributions + 1):
            if redistribution:
                errors = discretisation_errors(
                    current.stride, current.structure, current.parameters
                )
                widths = equidistribute(
                    current.stride.widths, errors, settings.degree, stage.intervals
                )
                stride = _resample(current.stride, widths)
            warm, options = current, None
            new_mesh = current is not None and (redistribution or current.structure != structure)
            if new_mesh and settings.carry_multipliers and same_form(current.structure, structure):
                warm = _carried_start(
                    current.multipliers, current.stride, current.structure, stride, structure
                )
                options = settings.stage_start
            current, report = _solve_on_mesh(
                index, stage, stride, morphology, condition, settings, warm, warm_options=options
            )
            reports.append(report)
            retry = stage.retry_with_mumps and settings.linear_solver != "mumps"
            if not report.success and retry:
                current, report = _solve_on_mesh(
                    index, stage, stride, morphology, condition, mumps, warm, warm_options=options
                )
                reports.append(report)
            if not report.success:
                return current.solution(reports)
    return current.solution(reports)


def refine(
    stride: CollocatedStride,
    morphology: Morphology,
    condition: Condition,
    intervals: int,
    settings: SolverSettings | None = None,
    mesh: str = "uniform",
    multipliers: Multipliers | None = None,
) -> StrideSolution:
    """Solve the last stage again from a solved ``stride`` on a mesh of ``intervals``.

    A mesh-convergence check of the same local optimum. With the optimum's ``multipliers``
    (:attr:`StrideSolution.multipliers`), they are carried onto the new mesh
    (:func:`quadgym.optim.multipliers.carry`) and one solve starts from both, with the settings'
    ``carried_start`` options; should it fail, the re-solve starts over from the stride alone.
    From the stride alone, an interior-point solve first pushes every variable off its bounds
    and can wander to another optimum, so a first solve holds the footfall positions (the
    gait's geometry) fixed, and a second frees them, warm-started from the first's multipliers.

    ``mesh``: ``"uniform"`` intervals, or ``"error"``: intervals that spread ``stride``'s own
    discretisation error evenly, fine where it is large
    (:func:`quadgym.optim.discretisation_error.equidistribute`).
    """
    if mesh not in ("uniform", "error"):
        raise ValueError(f"mesh must be 'uniform' or 'error', got {mesh!r}")
    settings = settings or SolverSettings()
    stage = replace(settings.stages[-1], intervals=intervals, redistributions=0)
    extensible = morphology.trunk.extensible
    coarse = replace(stage.structure(stride.degree, extensible), intervals=len(stride.widths))
    widths = np.full(intervals, 1.0 / intervals)
    if mesh == "error":
        parameters = parameter_vector(morphology, condition, stage, stride.widths)
        errors = discretisation_errors(stride, coarse, parameters)
        widths = equidistribute(stride.widths, errors, stride.degree, intervals)
    fine = _resample(stride, widths)
    index = len(settings.stages) + 1
    reports: list[StageReport] = []
    if multipliers is not None:
        start = _carried_start(
            multipliers, stride, coarse, fine, stage.structure(settings.degree, extensible)
        )
        current, report = _solve_on_mesh(
            index,
            stage,
            fine,
            morphology,
            condition,
            settings,
            warm=start,
            warm_options=settings.carried_start,
        )
        reports.append(report)
        if report.success:
            return current.solution(reports)
    locked, first = _solve_on_mesh(
        index, stage, fine, morphology, condition, settings, fix_footfalls=True
    )
    current, second = _solve_on_mesh(
        index, stage, locked.stride, morphology, condition, settings, warm=locked
    )
    return current.solution([*reports, first, second])


def tighten(
    solution: StrideSolution,
    morphology: Morphology,
    condition: Condition,
    factor: float,
    settings: SolverSettings | None = None,
    ipopt: tuple[tuple[str, object], ...] = (),
) -> StrideSolution:
    """Solve the last stage again on ``solution``'s mesh with its relaxation weights c_3
    (Eq 25) times ``factor`` (>= 1), from the solution's stride and multipliers, with the
    settings' ``carried_start`` options and the further IPOPT options ``ipopt``.

    A step further along the paper's continuation, which raises c_3 from stage to stage: a
    larger c_3 leaves less slack in Eq 22-24, so less violation of Eq 7, 8 and 10, at a higher
    J_tot (docs: results, "The highest speed", tabulates both against the factor at the
    Malinois' U'_H = 2.8). The returned solution's ``reports`` are ``solution``'s followed by
    this solve's.

    Raises:
        ValueError: for ``factor`` < 1, or if ``solution`` is not of the last stage's NLP on
            its mesh or holds no multipliers.
    """
    check_range("factor", factor, 1.0, math.inf, open_low=False)
    settings = settings or SolverSettings()
    last = settings.stages[-1]
    stage = replace(
        last,
        intervals=len(solution.stride.widths),
        redistributions=0,
        c3=tuple(factor * c for c in last.c3),
    )
    structure = stage.structure(settings.degree, morphology.trunk.extensible)
    if solution.structure != structure or solution.multipliers is None:
        raise ValueError(
            "tighten needs a solution of the last stage's NLP with its multipliers, got "
            f"{solution.structure} with{'out' if solution.multipliers is None else ''} multipliers"
        )
    multipliers = solution.multipliers
    start = _Iterate(solution.stride, structure, None, multipliers.bounds, multipliers.constraints)
    current, report = _solve_on_mesh(
        len(settings.stages) + 2,
        stage,
        solution.stride,
        morphology,
        condition,
        settings,
        warm=start,
        warm_options=settings.carried_start + tuple(ipopt),
    )
    return current.solution([*solution.reports, report])
