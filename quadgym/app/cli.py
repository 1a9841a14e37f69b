"""The ``quadgym`` command line: ``quadgym solve`` finds the optimal gait of a quadruped,
``quadgym sweep`` the optimal gaits over a grid of conditions, ``quadgym report`` tabulates and
plots a results store against the paper.

Run ``quadgym solve --help`` (``sweep --help``) for the options, stated in the paper's terms.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

__all__ = ["main"]


def _command(sub, name: str, help: str, description: str) -> argparse.ArgumentParser:
    """A subcommand whose --help shows every default."""
    return sub.add_parser(
        name,
        help=help,
        description=description,
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )


def _solve_parser(sub) -> None:
    p = _command(
        sub,
        "solve",
        help="find the energetically optimal gait by random multistart trajectory optimisation",
        description=(
            "Optimise one periodic stride of the Polet & Bertram (2019) quadruped for limb work "
            "plus a force-rate penalty per weight and distance (J_tot, Eq 19) from N seeded "
            "random initial guesses, validate every local optimum, and report the valid one of "
            "lowest cost (the pseudo-global optimum) with its gait. Every solve is stored in "
            "--out as it completes; rerunning the same command resumes where it stopped."
        ),
    )
    _problem_arguments(p, "dalmatian")
    _multistart_arguments(p)
    _output_arguments(p, "runs/dalmatian", "results folder: summary.json, solves/, figures/")
    p.set_defaults(func=_solve)


def _problem_arguments(p, default_preset: str) -> None:
    """The problem: preset, speed, stride, custom morphology, force-rate coefficient."""
    p.add_argument(
        "--preset",
        default=default_preset,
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
    _morphology_arguments(p)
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


def _morphology_arguments(p) -> None:
    """The custom-morphology flags (solve, sweep)."""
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


def _multistart_arguments(p) -> None:
    """Guesses, seeds, polishing, and the solver flags (solve, sweep)."""
    p.add_argument("--guesses", type=int, default=8, help="number of random initial guesses")
    p.add_argument(
        "--seed", type=int, default=0, help="seed of the first guess; guess i uses seed + i"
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
    _solver_arguments(p)


def _solver_arguments(p) -> None:
    """Workers, continuation meshes and validity flags (solve, sweep, compare)."""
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
        "--mesh-tolerance",
        type=float,
        default=1e-3,
        help="largest relative discretisation error of a valid solution",
    )
    p.add_argument(
        "--threshold", type=float, default=0.01, help="contact threshold for gait analysis [m g]"
    )


def _output_arguments(p, out: str, what: str) -> None:
    """The results folder ``--out`` (default ``out``, holding ``what``) and ``--no-progress``."""
    p.add_argument("--out", type=Path, default=Path(out), help=what)
    p.add_argument("--no-progress", action="store_true", help="hide the progress bars")


def _morphology_overrides(args) -> dict[str, float]:
    """The Morphology fields given by the custom-morphology flags."""
    given = {
        "fore_mass": args.fore_mass,
        "hind_leg_length": args.hind_leg,
        "fore_leg_length": args.fore_leg,
    }
    return {name: value for name, value in given.items() if value is not None}


def _solver_options(args) -> dict:
    """Solver settings, tolerances and contact threshold from the multistart flags."""
    from quadgym.optim.solve import SolverSettings
    from quadgym.optim.validate import Tolerances

    try:
        mesh = tuple(int(n) for n in args.mesh.split(","))
    except ValueError:
        raise ValueError(f"mesh must be comma-separated integers, got {args.mesh!r}") from None
    return {
        "settings": SolverSettings().with_mesh(mesh),
        "contact_threshold": args.threshold,
        "tolerances": Tolerances(mesh_error=args.mesh_tolerance),
    }


def _problem(args):
    from dataclasses import replace

    from quadgym.morphology import Condition, preset

    base = preset(args.preset)
    morph = replace(base.morphology, **_morphology_overrides(args))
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
    from quadgym.optim.job import Job
    from quadgym.optim.multistart import multistart, write_summary
    from quadgym.optim.polish import polish
    from quadgym.optim.solution_file import load_trajectory
    from quadgym.optim.store import ResultStore
    from quadgym.optim.summary import gait_table
    from quadgym.plots import save_gait_figures

    morph, cond = _problem(args)
    print(
        f"{args.preset}: m'_F={morph.fore_mass}, l'_H={morph.hind_leg_length}, "
        f"l'_F={morph.fore_leg_length}; U'_H={cond.speed}, D'={cond.stride_length:.3f}, "
        f"T_hat={cond.t_hat(morph):.3f}, c'_1={cond.force_rate_coefficient(morph):.3e}"
    )
    job = Job(morph, cond, seed=args.seed, store=str(args.out), **_solver_options(args))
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


def _sweep_parser(sub) -> None:
    p = _command(
        sub,
        "sweep",
        help="optimal gaits over a grid of presets, speeds and force-rate coefficients",
        description=(
            "Solve every condition of presets x speeds x c'_1D values from the same N seeded "
            "random guesses, polish each condition's best valid solves, and tabulate the "
            "optimal gait per condition in OUT/sweep_summary.csv. All solves of the sweep share "
            "one pool of workers, on this machine or on a Ray cluster. Each condition is stored "
            "in OUT/conditions/<preset>/U<U'_H>_c1D<c'_1D>/ as `quadgym solve --out` would "
            "store it; rerunning the same command resumes where it stopped."
        ),
    )
    p.add_argument(
        "--preset",
        action="append",
        help="Table 2 case(s) supplying the morphology and D'(U'_H), repeatable or a comma "
        "list: ridgeback_mix, dalmatian, labrador, malinois; default: malinois",
    )
    p.add_argument(
        "--speeds",
        default=None,
        help="U'_H values (Eq 28): a comma list, or start:stop:step with stop included "
        "(0.3:2.8:0.125 gives 21 speeds); default: each preset's measured speed",
    )
    p.add_argument(
        "--c1d",
        default="3e-3",
        help="c'_1D values, comma list; the coefficient used is c'_1 = c'_1D T_hat_D / T_hat",
    )
    _morphology_arguments(p)
    _multistart_arguments(p)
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
    _output_arguments(p, "runs/sweep", "sweep folder: sweep.json, sweep_summary.csv, conditions/")
    p.set_defaults(func=_sweep)


def _sweep(args) -> int:
    _check_solve_arguments(args)
    from quadgym.optim.sweep import SweepSpec, grid, parse_list, parse_speeds, run_sweep

    if args.address is not None and args.backend != "ray":
        raise ValueError("--address needs --backend ray")
    names = parse_list("--preset", ",".join(args.preset or ["malinois"]), str)
    speeds = None if args.speeds is None else parse_speeds(args.speeds, "--speeds")
    c1d = parse_list("--c1d", args.c1d)
    spec = SweepSpec(
        grid(names, speeds, c1d, _morphology_overrides(args)),
        guesses=args.guesses,
        first_seed=args.seed,
        polish=args.polish,
        polish_intervals=args.polish_mesh,
        **_solver_options(args),
    )
    print(
        f"sweep: {len(spec.points)} conditions x {spec.guesses} guesses on the {args.backend} "
        f"backend into {args.out}"
    )
    rows = run_sweep(
        spec,
        args.out,
        backend=args.backend,
        jobs=args.jobs,
        progress=not args.no_progress,
        address=args.address,
    )
    for row in rows:
        found = "no valid solution"
        if row["J_tot"] is not None:
            found = f"{row['gait']}, J_tot = {row['J_tot']:.4f}"
        print(f"{row['key']}: {found} ({row['valid']} of {row['guesses']} valid)")
    print(f"results: {args.out / 'sweep_summary.csv'}")
    return 0 if all(row["J_tot"] is not None for row in rows) else 1


def _report_parser(sub) -> None:
    p = _command(
        sub,
        "report",
        help="tabulate and plot a results store against the paper's reported values",
        description=(
            "Read a results store (a quadgym sweep folder with sweep.json, or one quadgym solve "
            "--out folder) and write OUT/report.md: every valid local optimum as a table "
            "(optima.csv), the paper's Fig 3-5 and 8-10 where the store has the data for them "
            "(PNG, each table also as CSV), each measured value beside the value Polet & "
            "Bertram (2019) state, and why any figure was skipped."
        ),
    )
    p.add_argument("store", type=Path, help="results store: a sweep or a solve folder")
    p.add_argument("--out", type=Path, default=None, help="report folder; default: STORE/report")
    p.set_defaults(func=_report)


def _report(args) -> int:
    from quadgym.app.report import load_store, write_report

    table = load_store(args.store)
    path = write_report(table, args.store / "report" if args.out is None else args.out)
    print(f"{len(table.optima)} valid optima in {len(table.conditions)} condition(s)")
    print(f"report: {path}")
    return 0


def _render_parser(sub) -> None:
    p = _command(
        sub,
        "render",
        help="write a video of a stored stride driven open loop through the MuJoCo env",
        description=(
            "Start the MuJoCo env at a stored solution's first state and drive it open loop "
            "with the solution's forces and footfalls (quadgym.envs.open_loop), rendering "
            "offscreen (MUJOCO_GL, default egl) to an MP4 or GIF. Open loop, the gait drifts "
            "after a few strides: the video shows that too; --periodic starts on the env's "
            "own periodic orbit of the replay instead (quadgym.envs.periodic), where it holds "
            "until its instability has grown from round-off."
        ),
    )
    p.add_argument("solution", type=Path, help="a solution .npz from a results store")
    p.add_argument("--strides", type=float, default=3.0, help="strides to simulate")
    p.add_argument("--every", type=int, default=1, help="render every n-th env step")
    p.add_argument(
        "--periodic",
        action="store_true",
        help="start on the env's periodic orbit of the replay, not the solution's first state",
    )
    p.add_argument("--width", type=int, default=640, help="frame width [pixels]")
    p.add_argument("--height", type=int, default=400, help="frame height [pixels]")
    p.add_argument(
        "--out", type=Path, default=Path("runs/render/rollout.mp4"), help=".mp4 or .gif file"
    )
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    p.set_defaults(func=_render)


def _render(args) -> int:
    from quadgym.checks import check_range

    check_range("--strides", args.strides, 0.02, 100.0)
    check_range("--every", args.every, 1, 1000, open_low=False)
    check_range("--width", args.width, 16, 4096, open_low=False)
    check_range("--height", args.height, 16, 4096, open_low=False)
    if not args.solution.is_file():
        raise ValueError(f"solution file {args.solution} does not exist")
    from quadgym.envs.open_loop import OpenLoop
    from quadgym.envs.quadruped_v0 import QuadrupedEnv
    from quadgym.envs.video import record_rollout
    from quadgym.optim.solution_file import load_trajectory

    stride = load_trajectory(args.solution)
    env = QuadrupedEnv(
        morphology=stride.morphology,
        speed=stride.condition.speed,
        stride_length=stride.condition.stride_length,
        render_mode="rgb_array",
        width=args.width,
        height=args.height,
    )
    loop = OpenLoop(env, stride)
    start = loop.reset_options()
    if args.periodic:
        from quadgym.envs.periodic import periodic_orbit

        orbit = periodic_orbit(loop)
        moduli = ", ".join(f"{m:.2f}" for m in orbit.moduli)
        print(f"periodic orbit: {orbit.distance:.3f} l_B per stride; multiplier moduli {moduli}")
        start = orbit.options
    steps = round(args.strides / env.dt_normalised)
    frames = record_rollout(
        env, loop.action, steps, args.out, args.every, start, not args.no_progress
    )
    print(f"{args.out}: {frames} frames, {env.trajectory().time[-1]:.2f} strides simulated")
    return 0


def _train_parser(sub) -> None:
    p = _command(
        sub,
        "train",
        help="train a PPO policy on a quadgym env (stable-baselines3)",
        description=(
            "PPO with VecNormalize on a registered quadgym env, hyperparameters from a YAML "
            "file keyed by env id. Writes the resolved config with the git revision, "
            "checkpoints, TensorBoard logs and evaluations.csv (cost of transport, speed, gait "
            "class) to --out; --resume continues from the latest checkpoint."
        ),
    )
    p.add_argument("--env", default="quadgym/Quadruped-Labrador-v0", help="env id")
    p.add_argument("--timesteps", type=int, default=None, help="total env steps (YAML default)")
    p.add_argument("--n-envs", type=int, default=None, help="training envs (YAML default)")
    p.add_argument("--seed", type=int, default=0, help="seed of PPO and the envs")
    p.add_argument("--hyperparams", type=Path, default=None, help="YAML file (default: shipped)")
    p.add_argument("--out", type=Path, default=Path("runs/train/labrador"), help="run folder")
    p.add_argument("--resume", action="store_true", help="continue from the latest checkpoint")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    p.set_defaults(func=_train)


def _train(args) -> int:
    from quadgym.train.config import DEFAULT_HYPERPARAMS, load_config

    config = load_config(
        args.env,
        args.hyperparams or DEFAULT_HYPERPARAMS,
        seed=args.seed,
        total_timesteps=args.timesteps,
        n_envs=args.n_envs,
    )
    from quadgym.train.ppo import train

    train(config, args.out, resume=args.resume, progress=not args.no_progress)
    print(f"policy: {args.out / 'policy.zip'}; evaluations: {args.out / 'evaluations.csv'}")
    return 0


def _compare_parser(sub) -> None:
    p = _command(
        sub,
        "compare",
        help="warm starts from a trained policy against random multistart",
        description=(
            "Solve N seeded random guesses and K guesses proposed by a trained policy's "
            "rollouts (quadgym.train.propose) at one condition; write DIR/comparison.csv, "
            "DIR/comparison.md and DIR/anytime.png: the best J_tot of each method, gait and "
            "lags, the policy's own cost of transport in simulation, and the solves and solver "
            "time each needed to come within 1 % of the best found by either."
        ),
    )
    _problem_arguments(p, "labrador")
    p.add_argument("--random", type=int, default=50, help="random guesses N")
    p.add_argument("--warm", type=int, default=5, help="warm starts K from the policy")
    p.add_argument(
        "--polish",
        type=int,
        default=3,
        help="re-solve this many of each method's best solves on 48 intervals (0: none)",
    )
    p.add_argument(
        "--policy",
        type=Path,
        default=None,
        help="trained policy folder (policy.zip, vecnormalize.pkl, config.yml); default: the "
        "shipped policy of the preset, train/policies/<preset>",
    )
    _solver_arguments(p)
    _output_arguments(p, "runs/compare/labrador", "comparison folder")
    p.set_defaults(func=_compare)


def _compare(args) -> int:
    from quadgym.checks import check_range

    check_range("--random", args.random, 1, 100000, open_low=False)
    check_range("--warm", args.warm, 1, 1000, open_low=False)
    check_range("--polish", args.polish, 0, 1000, open_low=False)
    check_range("--jobs", args.jobs, 1, 1024, open_low=False)
    from quadgym.optim.job import Job
    from quadgym.train.compare import compare
    from quadgym.train.evaluate import env_at
    from quadgym.train.policies import shipped_policy
    from quadgym.train.ppo import load_policy
    from quadgym.train.propose import warm_starts

    morph, cond = _problem(args)
    folder = args.policy or shipped_policy(args.preset)
    model, normalize, config = load_policy(folder)
    env = env_at(config.env_id, config.env_kwargs, morph, cond)
    proposals = warm_starts(model, env, args.warm, normalize=normalize)
    if not proposals:
        raise ValueError(f"the policy in {folder} completed no usable stride at this condition")
    mean_actions = [p.rollout for p in proposals if p.deterministic]
    policy_cot = mean_actions[0].cost_of_transport if mean_actions else math.nan
    print(
        f"{len(proposals)} proposals from {folder}; the policy's mean actions in simulation: "
        f"CoT {policy_cot:.3f}, gait {mean_actions[0].gait if mean_actions else 'none'}; "
        f"gaits of all proposals' rollouts: {sorted({p.rollout.gait for p in proposals})}"
    )
    job = Job(morph, cond, seed=0, store=str(args.out / "random"), **_solver_options(args))
    results = compare(
        job,
        proposals,
        args.random,
        args.out,
        args.jobs,
        not args.no_progress,
        policy_cot,
        polish=args.polish,
    )
    print((args.out / "comparison.md").read_text())
    return 0 if all(r.valid for r in results) else 1


def _evaluate_parser(sub) -> None:
    p = _command(
        sub,
        "evaluate",
        help="a trained policy's gait, cost of transport and speed at a range of speeds",
        description=(
            "Run a trained policy's mean actions for one episode per seed at each speed "
            "(a speed-conditioned policy is pinned to each speed in turn) and write "
            "DIR/evaluation.csv and DIR/evaluation.md (strides completed, whether it fell, "
            "cost of transport and speed ratio in simulation, gait class, duty factors, lags) "
            "and DIR/evaluation.png (cost, mean duty factor and Pair Lag against U'_H)."
        ),
    )
    p.add_argument("--preset", default="malinois", help="Table 2 case (morphology, D'(U'_H))")
    p.add_argument(
        "--speeds",
        default=None,
        help="U'_H values, a comma list or start:stop:step; default: the policy's "
        "speed_range in steps of 0.1, or the preset's measured speed",
    )
    p.add_argument("--seeds", type=int, default=2, help="episodes (reset seeds 0..) per speed")
    p.add_argument(
        "--policy",
        type=Path,
        default=None,
        help="trained policy folder; default: the preset's shipped policy",
    )
    _output_arguments(p, "runs/evaluate/malinois", "evaluation folder")
    p.set_defaults(func=_evaluate)


def _evaluate(args) -> int:
    from quadgym.checks import check_range

    check_range("--seeds", args.seeds, 1, 1000, open_low=False)
    from quadgym.app.report import markdown_table, write_csv
    from quadgym.morphology import preset
    from quadgym.optim.sweep import parse_speeds
    from quadgym.train.evaluate import speed_figure, speed_table
    from quadgym.train.policies import shipped_policy
    from quadgym.train.ppo import load_policy

    case = preset(args.preset)
    folder = args.policy or shipped_policy(args.preset)
    model, normalize, config = load_policy(folder)
    if args.speeds is not None:
        speeds = parse_speeds(args.speeds)
    elif config.env_kwargs.get("speed_range") is not None:
        low, high = config.env_kwargs["speed_range"]
        speeds = parse_speeds(f"{low}:{high}:0.1")
    else:
        speeds = [case.speed]
    conditions = [case.condition(u) for u in speeds]
    rows = speed_table(model, normalize, config, case.morphology, conditions, args.seeds)
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv(args.out / "evaluation.csv", rows)
    table = markdown_table(rows)
    (args.out / "evaluation.md").write_text(f"Policy {folder}, preset {args.preset}\n\n{table}\n")
    speed_figure(rows).savefig(args.out / "evaluation.png", dpi=120)
    print(table)
    print(f"table and plot: {args.out}/evaluation.csv, .md, .png")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="quadgym",
        description="Energetically optimal gaits of the Polet & Bertram (2019) quadruped.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    _solve_parser(sub)
    _sweep_parser(sub)
    _report_parser(sub)
    _render_parser(sub)
    _train_parser(sub)
    _compare_parser(sub)
    _evaluate_parser(sub)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as err:
        parser.exit(2, f"quadgym {args.command}: error: {err}\n")


if __name__ == "__main__":
    sys.exit(main())
