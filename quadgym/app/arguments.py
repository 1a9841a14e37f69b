"""Argument groups shared by the ``quadgym`` subcommands: the problem (preset, speed, stride,
custom morphology, force-rate coefficient), the multistart, polishing, the portfolio's
methods, the solver, the backend and the output folder, their conversion into the library's
types, and the defaults every command shares. Values are checked by the library, once: a bad
one raises its ``ValueError``, which :func:`quadgym.app.cli.main` reports."""

from __future__ import annotations

import argparse
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from quadgym.morphology import (
    CUSTOM,
    PRESETS,
    SPEED_STRIDE_RELATION,
    TRUNK_KINDS,
    Condition,
    Morphology,
    Trunk,
    body_name,
    preset,
)
from quadgym.optim.linear_solver import DEFAULT_LINEAR_SOLVER, LINEAR_SOLVERS
from quadgym.optim.polish import POLISH_INTERVALS

__all__ = [
    "DEFAULT_GUESSES",
    "DEFAULT_POLISH",
    "DEFAULT_PRESET",
    "SPEED_PRESET",
    "NoResult",
    "Problem",
    "backend",
    "backend_arguments",
    "check_custom_sweep",
    "command",
    "methods",
    "morphology_arguments",
    "morphology_overrides",
    "multistart_arguments",
    "output_arguments",
    "polish_arguments",
    "portfolio_arguments",
    "problem",
    "problem_arguments",
    "rerun_hint",
    "solver_arguments",
    "solver_options",
]

#: The preset of the commands at one condition (solve, compare): the Dalmatian, the case the
#: paper fits c'_1D on (Fig 3-4).
DEFAULT_PRESET = "dalmatian"
#: The preset of the commands over speeds (sweep, compare --speeds, evaluate): the Malinois, the
#: one case with a stride length against speed (Table 2, Fig 8-10).
SPEED_PRESET = "malinois"
#: Seeded random guesses of a multistart (solve and sweep --guesses, compare --random).
DEFAULT_GUESSES = 8
#: Lowest-cost valid solves re-solved on the polishing mesh (solve, sweep, compare --polish).
DEFAULT_POLISH = 5


class NoResult(Exception):
    """A command ran and wrote what it found, but found no answer to its question (e.g. no
    valid solve): the command line prints the message and exits with status 1."""


def rerun_hint(flag: str) -> str:
    """How to go on after a :class:`NoResult` of too few guesses: a larger ``flag``."""
    return f"a rerun with a larger {flag} keeps the stored solves and solves only the new seeds"


def command(sub, name: str, help: str, description: str) -> argparse.ArgumentParser:
    """A subcommand whose --help shows every default."""
    return sub.add_parser(
        name,
        help=help,
        description=description,
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )


def problem_arguments(p, default_preset: str | None = DEFAULT_PRESET) -> None:
    """The problem: preset, speed, stride, custom morphology, force-rate coefficient.
    ``default_preset`` None leaves the preset to the command (say which in its help)."""
    p.add_argument(
        "--preset",
        default=default_preset,
        help="Table 2 case supplying the morphology, speed and stride length: "
        "ridgeback_mix, dalmatian, labrador or malinois"
        + ("" if default_preset else f"; default: {DEFAULT_PRESET}, {SPEED_PRESET} with --speeds"),
    )
    p.add_argument(
        "--speed",
        type=float,
        default=None,
        help="U'_H = U / sqrt(g l_Hmax), speed as the square root of the hind-leg "
        "Froude number (Eq 28); default: the preset's measured speed",
    )
    relation = SPEED_STRIDE_RELATION.formula()
    p.add_argument(
        "--stride",
        type=float,
        default=None,
        help="stride length D' = D / l_B; default: the preset's D'(U'_H) (its measured D' at "
        f"every speed for the single-speed presets, {relation} for malinois); for a custom "
        f"body (--fore-mass, --hind-leg or --fore-leg other than the preset's) D' = "
        f"{relation}, the Malinois's stride length against speed (Table 2, [40]), the one "
        "such relation of the paper",
    )
    morphology_arguments(p)
    p.add_argument(
        "--c1d",
        type=float,
        default=3e-3,
        help="c'_1D, force-rate coefficient at the Dalmatian's time constant; the "
        "coefficient used is c'_1 = c'_1D T_hat_D / T_hat (Methods)",
    )
    p.add_argument(
        "--c1",
        type=float,
        default=None,
        help="c'_1 used as is, without the T_hat scaling (overrides --c1d)",
    )


def morphology_arguments(p) -> None:
    """The custom-morphology flags (solve, sweep, compare); a body they change is "custom"."""
    p.add_argument(
        "--fore-mass",
        type=float,
        default=None,
        help="m'_F, fraction of body mass at the shoulders (custom morphology)",
    )
    p.add_argument(
        "--hind-leg",
        type=float,
        default=None,
        help="l'_Hmax, standing hip-to-pes length per body length l_B",
    )
    p.add_argument(
        "--fore-leg",
        type=float,
        default=None,
        help="l'_Fmax, standing shoulder-to-manus length per body length l_B",
    )
    p.add_argument(
        "--trunk",
        choices=TRUNK_KINDS,
        default="rigid",
        help="the trunk between hip and shoulder: rigid (the paper's, default), active (an "
        "extending actuator costed as a leg) or elastic (a costless spring of rest length l_B)",
    )
    p.add_argument(
        "--trunk-stiffness",
        type=float,
        default=None,
        help="k'_T = k l_B / (m g), the elastic trunk's spring stiffness (with --trunk elastic)",
    )
    p.add_argument(
        "--trunk-actuated",
        action="store_true",
        help="an actuator beside the elastic trunk's spring (with --trunk elastic)",
    )
    p.add_argument(
        "--trunk-range",
        default=None,
        help="MIN,MAX bounds of the extensible trunk's length [l_B]; default 0.8,1.2",
    )


def multistart_arguments(p) -> None:
    """Guesses, seeds, polishing, and the solver flags (solve, sweep)."""
    p.add_argument(
        "--guesses", type=int, default=DEFAULT_GUESSES, help="number of random initial guesses"
    )
    p.add_argument(
        "--seed", type=int, default=0, help="seed of the first guess; guess i uses seed + i"
    )
    polish_arguments(
        p,
        DEFAULT_POLISH,
        "re-solve this many of the lowest-cost valid solutions on a finer mesh and choose "
        "the optimum among them (0: report the multistart's own)",
    )
    solver_arguments(p)


def polish_arguments(p, default: int, help: str) -> None:
    """``--polish`` (how many solves are polished: ``help``, default ``default``) and
    ``--polish-intervals`` (their mesh)."""
    p.add_argument("--polish", type=int, default=default, help=help)
    p.add_argument(
        "--polish-intervals",
        type=int,
        default=POLISH_INTERVALS,
        help="mesh intervals of the polishing re-solves",
    )


def portfolio_arguments(p) -> None:
    """The methods of the default search beside the random guesses (solve)."""
    from quadgym.train.portfolio import METHODS, PROPOSALS, TEMPLATES

    p.add_argument(
        "--methods",
        default=",".join(METHODS),
        help="comma-separated methods of the search: random (seeded random guesses, the "
        "paper's method), templates (the gait templates suited to the condition), proposer "
        "(the preset's shipped policy where it was trained at the condition, else the general "
        "proposer where the body and speed lie in its ranges); the answer is the best valid "
        "optimum of all, and the summary names the methods within 1 %% of it",
    )
    p.add_argument("--templates", type=int, default=TEMPLATES, help="gait templates solved (0-6)")
    p.add_argument("--proposals", type=int, default=PROPOSALS, help="proposer warm starts solved")


def backend_arguments(p) -> None:
    """Where the solves run: ``--backend`` and ``--address`` (sweep, compare --speeds, loop)."""
    p.add_argument(
        "--backend",
        choices=("local", "ray"),
        default="local",
        help="where solves run: local worker processes (--jobs), or Ray (a cluster at "
        "--address, else a local Ray instance with --jobs CPUs)",
    )
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster address HEAD:6379 (with --backend ray); OUT must then be on a "
        "filesystem shared by every node",
    )


def backend(args):
    """The :class:`~quadgym.optim.backends.Backend` of ``--backend``, ``--jobs``, ``--address``."""
    from quadgym.optim.backends import Backend

    return Backend(args.backend, args.jobs, args.address)


def methods(args) -> tuple[str, ...]:
    """The ``--methods`` list (the portfolio checks it:
    :func:`quadgym.train.portfolio.find_optimal_gait`)."""
    return tuple(m.strip() for m in args.methods.split(",") if m.strip())


def solver_arguments(p) -> None:
    """Workers, continuation meshes and validity flags (solve, sweep, compare)."""
    p.add_argument(
        "--jobs",
        type=int,
        default=os.cpu_count() or 1,
        help="worker processes (on Linux forked after this process built the CasADi problems)",
    )
    p.add_argument(
        "--continuation",
        default="fine-relaxed",
        help="the continuation stages: fine-relaxed (every stage on the final mesh, the first "
        "under weak complementarity penalties), fine (the same with the paper's first stage, "
        "without them), coarse (fine on 8, 8, 16 and 24 intervals, as the paper's growing "
        "meshes) or coarse-redistributed (coarse, the third stage solved again on a mesh "
        "redistributed by its estimated error); a results folder resumes only with the "
        "continuation it was made with",
    )
    p.add_argument(
        "--mesh",
        default=None,
        help="mesh intervals of the four continuation stages (weak or no complementarity "
        "penalties; c_3 = [100, 10, 10]; twice c_3 = [1000, 100, 100]), each with 3 Radau "
        "points (default: the continuation's, 24,24,24,24 for fine-relaxed)",
    )
    p.add_argument(
        "--mesh-tolerance",
        type=float,
        default=1e-3,
        help="largest relative discretisation error of a valid solution",
    )
    p.add_argument(
        "--linear-solver",
        choices=LINEAR_SOLVERS,
        default=DEFAULT_LINEAR_SOLVER,
        help="IPOPT's linear solver: QDLDL (LDL^T without pivoting; about half MUMPS's time "
        "per iteration, other iterates; a stage it fails is solved again with MUMPS) or MUMPS "
        "(threshold pivoting); a results folder resumes only with the solver it was made with",
    )
    p.add_argument(
        "--threshold", type=float, default=0.01, help="contact threshold for gait analysis [m g]"
    )


def output_arguments(p, out: str | None, what: str) -> None:
    """The results folder ``--out`` (default ``out``, holding ``what``; None: the command
    chooses, as ``what`` says) and ``--no-progress``."""
    p.add_argument("--out", type=Path, default=None if out is None else Path(out), help=what)
    p.add_argument("--no-progress", action="store_true", help="hide the progress bars")


def morphology_overrides(args) -> dict[str, Any]:
    """The Morphology fields given by the custom-morphology and trunk flags."""
    given = {
        "fore_mass": args.fore_mass,
        "hind_leg_length": args.hind_leg,
        "fore_leg_length": args.fore_leg,
        "trunk": trunk(args),
    }
    return {name: value for name, value in given.items() if value is not None}


def trunk(args) -> Trunk | None:
    """The :class:`~quadgym.morphology.Trunk` of the trunk flags; None for a rigid trunk.

    Raises:
        ValueError: naming the flag, for a stiffness without an elastic trunk, a range that is
            not two numbers, or a trunk the model refuses.
    """
    kind = getattr(args, "trunk", "rigid")
    stiffness, actuated, bounds = args.trunk_stiffness, args.trunk_actuated, args.trunk_range
    if kind != "elastic" and (stiffness is not None or actuated):
        raise ValueError("--trunk-stiffness and --trunk-actuated need --trunk elastic")
    if kind == "rigid":
        if bounds is not None:
            raise ValueError("--trunk-range needs an extensible trunk (--trunk active or elastic)")
        return None
    fields: dict[str, Any] = {"kind": kind, "actuated": actuated}
    if kind == "elastic":
        if stiffness is None:
            raise ValueError("--trunk elastic needs --trunk-stiffness (k'_T, in (0, 1000])")
        fields["stiffness"] = stiffness
    if bounds is not None:
        try:
            fields["min_length"], fields["max_length"] = (float(v) for v in bounds.split(","))
        except ValueError:
            raise ValueError(f"--trunk-range must be MIN,MAX, got {bounds!r}") from None
    try:
        return Trunk(**fields)
    except ValueError as err:
        raise ValueError(f"--trunk: {err}") from None


def solver_options(args) -> dict:
    """Solver settings, tolerances and contact threshold from the multistart flags."""
    from quadgym.optim.solve import SolverSettings, continuation
    from quadgym.optim.validate import Tolerances

    settings = SolverSettings(stages=continuation(args.continuation))
    if args.mesh is not None:
        try:
            mesh = tuple(int(n) for n in args.mesh.split(","))
        except ValueError:
            raise ValueError(
                f"--mesh must be comma-separated integers, got {args.mesh!r}"
            ) from None
        try:
            settings = settings.with_mesh(mesh)
        except ValueError as err:
            raise ValueError(f"--mesh: {err}") from None
    return {
        "settings": settings.with_linear_solver(args.linear_solver),
        "contact_threshold": args.threshold,
        "tolerances": Tolerances(mesh_error=args.mesh_tolerance),
    }


@dataclass(frozen=True)
class Problem:
    """The problem the flags describe.

    Attributes:
        name: the body's name: its preset's, or ``"custom"`` for a body the morphology flags
            changed (:func:`quadgym.morphology.body_name`).
        morphology, condition: the problem solved.
        speed_source, stride_source: where U'_H and D' came from, as printed after them.
    """

    name: str
    morphology: Morphology
    condition: Condition
    speed_source: str
    stride_source: str

    def describe(self) -> str:
        """One line: the name, body, condition (U'_H and D' with their sources), T_hat and the
        c'_1 used."""
        m, c = self.morphology, self.condition
        trunk = "" if not m.trunk.extensible else f", {m.trunk.label()} trunk"
        return (
            f"{self.name}: m'_F={m.fore_mass}, l'_Hmax={m.hind_leg_length}, "
            f"l'_Fmax={m.fore_leg_length}{trunk}; U'_H={c.speed} {self.speed_source}; "
            f"D'={c.stride_length:.3f} {self.stride_source}; T_hat={c.t_hat(m):.3f}, "
            f"c'_1={c.force_rate_coefficient(m):.3e}"
        )


def problem(args, preset_name: str | None = None) -> Problem:
    """The :class:`Problem` of the problem flags on the preset ``preset_name`` (default
    ``--preset``). U'_H is ``--speed`` if given, else the preset's measured speed. D' is
    ``--stride`` if given; else, for a body that is a preset's, that preset's D'(U'_H), and
    for a custom body :data:`~quadgym.morphology.SPEED_STRIDE_RELATION`."""
    base = preset(preset_name or args.preset)
    morph = replace(base.morphology, **morphology_overrides(args))
    name = body_name(morph)
    speed, speed_source = args.speed, "given by --speed"
    if speed is None:
        speed, speed_source = base.speed, f"(the {base.name}'s measured speed, Table 2)"
    if args.stride is not None:
        stride, stride_source = args.stride, "given by --stride"
    elif name == CUSTOM:
        stride = SPEED_STRIDE_RELATION(speed)
        stride_source = (
            f"from the Malinois's D' = {SPEED_STRIDE_RELATION.formula()} (Table 2), the stride "
            "of a custom body; --stride sets it"
        )
    else:
        relation = PRESETS[name].stride
        stride = relation(speed)
        stride_source = (
            f"from the {name}'s D' = {relation.formula()} (Table 2)"
            if relation.slope
            else f"(the {name}'s measured D' at U'_H = {PRESETS[name].speed}, Table 2, used "
            "at every speed)"
        )
    condition = Condition(
        speed=speed,
        stride_length=stride,
        force_rate_coefficient_dalmatian=args.c1d,
        force_rate_coefficient_override=args.c1,
    )
    return Problem(name, morph, condition, speed_source, stride_source)


def check_custom_sweep(names: list[str], overrides: dict[str, float]) -> None:
    """Refuse a custom body over a preset whose D' is fixed (sweep, compare --speeds): a custom
    body strides by :data:`~quadgym.morphology.SPEED_STRIDE_RELATION`, as in ``solve``, and
    over speeds only the Malinois preset supplies it."""
    for name in names:
        case = preset(name)
        if (
            case.stride != SPEED_STRIDE_RELATION
            and body_name(replace(case.morphology, **overrides)) == CUSTOM
        ):
            raise ValueError(
                f"--preset {name} strides by D' = {case.stride.formula()} at every speed; a "
                f"custom body (--fore-mass, --hind-leg, --fore-leg) strides by D' = "
                f"{SPEED_STRIDE_RELATION.formula()}: give --preset malinois"
            )
