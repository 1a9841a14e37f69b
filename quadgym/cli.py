"""The ``quadgym`` command line: ``quadgym solve`` finds the optimal gait of a quadruped.

Run ``quadgym solve --help`` for the options, stated in the paper's terms.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

__all__ = ["main"]


def _solve_parser(sub) -> None:
    p = sub.add_parser(
        "solve",
        help="find the energetically optimal gait by random multistart trajectory optimisation",
        description=(
            "Optimise one periodic stride of the Polet & Bertram (2019) quadruped for limb work "
            "plus a force-rate penalty per weight and distance (J_tot, Eq 19) from N seeded "
            "random initial guesses, validate every local optimum, and report the valid one of "
            "lowest cost (the pseudo-global optimum) with its gait. Every solve is stored in "
            "--out as it completes; rerunning the same command resumes where it stopped."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument(
        "--preset",
        default="dalmatian",
        help="Table 2 case supplying the morphology, speed and stride length: "
        "ridgeback_mix, dalmatian, labrador or malinois",
    )
    p.add_argument(
        "--speed",
        type=float,
        default=None,
        help="U'_H = U / sqrt(g l_Hmax), speed as the square root of the hind-leg "
        "Froude number (Eq 28); default: the preset's measured speed",
    )
    p.add_argument(
        "--stride",
        type=float,
        default=None,
        help="stride length D' = D / l_B; default: the preset's D'(U'_H) (fixed for "
        "the single-speed presets, 1.04 + 1.36 U'_H for malinois)",
    )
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
    p.add_argument("--guesses", type=int, default=8, help="number of random initial guesses")
    p.add_argument(
        "--seed", type=int, default=0, help="seed of the first guess; guess i uses seed + i"
    )
    p.add_argument(
        "--jobs",
        type=int,
        default=os.cpu_count() or 1,
        help="worker processes (each builds its own CasADi problem)",
    )
    p.add_argument(
        "--mesh",
        default="8,8,16,24",
        help="mesh intervals of the four continuation stages (no complementarity "
        "penalties; c_3 = [100, 10, 10]; c_3 = [1000, 100, 100] with one mesh "
        "redistribution; c_3 = [1000, 100, 100]), each with 3 Radau points",
    )
    p.add_argument(
        "--polish",
        type=int,
        default=5,
        help="re-solve this many of the lowest-cost valid solutions on a finer mesh and choose "
        "the optimum among them (0: report the multistart's own)",
    )
    p.add_argument(
        "--polish-mesh", type=int, default=48, help="mesh intervals of the polishing re-solves"
    )
    p.add_argument(
        "--mesh-tolerance",
        type=float,
        default=1e-3,
        help="largest relative discretisation error of a valid solution",
    )
    p.add_argument(
        "--threshold", type=float, default=0.01, help="contact threshold for gait analysis [m g]"
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("runs/dalmatian"),
        help="results folder: summary.json, solves/, figures/",
    )
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    p.set_defaults(func=_solve)


def _problem(args):
    from quadgym.morphology import Condition, Morphology, preset

    base = preset(args.preset)
    morph = base.morphology
    if any(v is not None for v in (args.fore_mass, args.hind_leg, args.fore_leg)):
        morph = Morphology(
            fore_mass=morph.fore_mass if args.fore_mass is None else args.fore_mass,
            hind_leg_length=morph.hind_leg_length if args.hind_leg is None else args.hind_leg,
            fore_leg_length=morph.fore_leg_length if args.fore_leg is None else args.fore_leg,
            body_length=morph.body_length,
        )
    speed = base.speed if args.speed is None else args.speed
    stride = base.stride(speed) if args.stride is None else args.stride
    cond = Condition(
        speed=speed,
        stride_length=stride,
        force_rate_coefficient_dalmatian=args.c1d,
        force_rate_coefficient_override=args.c1,
    )
    return morph, cond


def _check_solve_arguments(args) -> None:
    """Reject bad counts and thresholds before anything is imported or solved."""
    from quadgym.checks import check_range

    for flag, value, low in (
        ("--polish", args.polish, 0),
        ("--polish-mesh", args.polish_mesh, 2),
        ("--guesses", args.guesses, 1),
        ("--jobs", args.jobs, 1),
        ("--seed", args.seed, 0),
    ):
        if value < low:
            raise ValueError(f"{flag} must be an integer >= {low}, got {value}")
    check_range("--threshold (contact force, m g)", args.threshold, 0.0, 10.0)
    check_range("--mesh-tolerance", args.mesh_tolerance, 0.0, 1.0)


def _solve(args) -> int:
    _check_solve_arguments(args)
    from optim.job import Job
    from optim.multistart import multistart, write_summary
    from optim.polish import polish
    from optim.solution_file import load_trajectory
    from optim.solve import SolverSettings
    from optim.store import ResultStore
    from optim.summary import gait_table
    from optim.validate import Tolerances
    from quadgym.plots import save_gait_figures

    morph, cond = _problem(args)
    print(
        f"{args.preset}: m'_F={morph.fore_mass}, l'_H={morph.hind_leg_length}, "
        f"l'_F={morph.fore_leg_length}; U'_H={cond.speed}, D'={cond.stride_length:.3f}, "
        f"T_hat={cond.t_hat(morph):.3f}, c'_1={cond.force_rate_coefficient(morph):.3e}"
    )
    try:
        mesh = tuple(int(n) for n in args.mesh.split(","))
    except ValueError:
        raise ValueError(f"mesh must be comma-separated integers, got {args.mesh!r}") from None
    job = Job(
        morph,
        cond,
        seed=args.seed,
        store=str(args.out),
        settings=SolverSettings().with_mesh(mesh),
        contact_threshold=args.threshold,
        tolerances=Tolerances(mesh_error=args.mesh_tolerance),
    )
    multistart(
        job, args.guesses, first_seed=args.seed, jobs=args.jobs, progress=not args.no_progress
    )
    polish(
        job,
        top=args.polish,
        intervals=args.polish_mesh,
        jobs=args.jobs,
        progress=not args.no_progress,
    )
    summary = write_summary(ResultStore(args.out))
    print(gait_table(summary))
    best = summary["best"]
    if best is not None:
        store = ResultStore(args.out, best["folder"])
        trajectory = load_trajectory(store.solution_path(best["seed"]))
        title = (
            f"{args.preset}, U'_H = {cond.speed}: {best['gait']}, "
            f"J_tot = {best['cost_of_transport']:.4f}"
        )
        paths = save_gait_figures(
            trajectory, args.out / "figures", threshold=args.threshold, title=title
        )
        print("figures:", ", ".join(str(p) for p in paths))
    print(f"results: {args.out / 'summary.json'}")
    return 0 if best is not None else 1


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="quadgym",
        description="Energetically optimal gaits of the Polet & Bertram (2019) quadruped.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    _solve_parser(sub)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as err:
        parser.exit(2, f"quadgym {args.command}: error: {err}\n")


if __name__ == "__main__":
    sys.exit(main())
