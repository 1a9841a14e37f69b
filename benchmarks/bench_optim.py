"""Benchmark of the optimiser: time per guess, iterations, validity, NLP size, multistart scaling.

Run from the repository root:

    python benchmarks/bench_optim.py                      # Dalmatian and Labrador, 8 guesses
    python benchmarks/bench_optim.py --preset labrador --guesses 20

For each preset it solves the same seeded guesses in this process on one core with the default
settings (the ``fine`` continuation: every stage on 24 intervals), with IPOPT's other linear
solver (``quadgym.optim.linear_solver``: MUMPS, where QDLDL is the default) and with the
``coarse`` continuation (``--continuation coarse``: stages on 8, 8, 16 and 24 intervals) and the
default's linear solver, interleaved guess by guess so that all meet the machine in the same
state. For each it prints the median wall time per guess (all stages, validation
included), IPOPT iterations, the fraction of valid solutions, the fraction within 5 % of the
best and the best J_tot; then the ratio of each median to the default's. It solves
``--throughput-guesses`` seeded guesses (32; the first of them those of the one-core pass, the
rest on one core too) once more as a multistart on all cores (default settings) and prints the
ratio of multistart throughput on all cores to one core (on 8 guesses of unequal length the
last guess's tail on one worker would decide it), and the NLP size of each stage. The one-core
passes pay the NLP build once, as every multistart worker does.

Then it polishes the best valid solves of the default settings' pass with each linear solver, in
turn, as polishing does by default: from the stored multipliers carried onto an error-driven
mesh of ``POLISH_INTERVALS`` (``quadgym.optim.multipliers``), with the seconds, J_tot and
validity of each.

It times the Hessian of the Lagrangian per evaluation on the 8- and 24-interval meshes, side by
side: as IPOPT evaluates it, summed from the compiled per-point Hessian
(``quadgym.optim.point_hessian``), the same sum with the per-point Hessian interpreted (as
without a C compiler), and CasADi's Hessian of the whole stride's Lagrangian, its common
subexpressions merged (``casadi.hessian`` of the NLP's Lagrangian, interpreted).

It also times, side by side, what a fresh process pays to build the solvers of every stage:
with the on-disk derivative cache (``quadgym.optim.derivative_cache``, warm after the first
build) and without it (``QUADGYM_CACHE=off``: every derivative derived afresh); a multistart pays
this once, in the parent, before it forks its workers. What a forked worker pays before its
first solve is timed as well (the same builds, found already done).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, replace
from unittest import mock

import casadi as ca
import numpy as np

from quadgym.morphology import preset
from quadgym.optim.job import Job, run_job
from quadgym.optim.linear_solver import LINEAR_SOLVERS
from quadgym.optim.multistart import multistart, pool_map
from quadgym.optim.point_hessian import lagrangian_hessian
from quadgym.optim.polish import POLISH_INTERVALS, top_polishable
from quadgym.optim.record import best
from quadgym.optim.solution_file import load_multipliers, load_stride
from quadgym.optim.solve import COARSE_STAGES, DEFAULT_CONTINUATION, SolverSettings, refine
from quadgym.optim.store import ResultStore
from quadgym.optim.transcription import NLPStructure, build_nlp, lagrangian_seeds
from quadgym.optim.validate import validate

#: Labels of the Hessian table: the default's way, and CasADi's Hessian of the whole stride.
SUMMED_COMPILED = "summed, compiled (default)"
WHOLE_STRIDE = "whole stride (CasADi's Hessian)"


def nlp_sizes(settings: SolverSettings) -> list[str]:
    sizes = []
    for stage in settings.stages:
        nlp = build_nlp(stage.structure(settings.degree)).nlp
        sizes.append(f"N={stage.intervals}: {nlp['x'].numel()} vars, {nlp['g'].numel()} cons")
    return sizes


_BUILD = """
import time
t = time.perf_counter()
from quadgym.optim.solve import SolverSettings
from quadgym.optim.transcription import build_nlp
s = SolverSettings()
for stage in s.stages:
    build_nlp(stage.structure(s.degree)).solver()
print(time.perf_counter() - t)
"""


def worker_build_seconds(cache: bool) -> float:
    """Seconds a fresh process takes to build every stage's solver (imports included)."""
    env = dict(os.environ)
    if not cache:
        env["QUADGYM_CACHE"] = "off"
    out = subprocess.run(
        [sys.executable, "-c", _BUILD], env=env, check=True, capture_output=True, text=True
    )
    return float(out.stdout.split()[-1])


@dataclass(frozen=True)
class _BuildProbe:
    """A task for the pool: build every structure of ``settings`` and time it in the worker."""

    settings: SolverSettings

    def structures(self):
        return self.settings.structures()


def _time_builds(task: _BuildProbe) -> float:
    start = time.perf_counter()
    for structure in task.settings.structures():
        build_nlp(structure).solver()
    return time.perf_counter() - start


def forked_worker_build_seconds(jobs: int) -> float:
    """Largest time a pool worker spends building its solvers before its first solve."""
    seconds: list[float] = []
    pool_map(_time_builds, [_BuildProbe(SolverSettings())] * max(jobs, 2), jobs, seconds.append)
    return max(seconds)


def hessian_milliseconds(intervals: int, rounds: int = 300) -> dict[str, float]:
    """Milliseconds per evaluation of the Hessian of the Lagrangian on ``intervals`` (relaxed
    stages' NLP), at random inputs, each way in turn, ``rounds`` times."""
    structure = NLPStructure(intervals)
    transcription = build_nlp(structure)
    nlp = transcription.nlp
    seeds = lagrangian_seeds(structure)
    point = transcription.functions["dynamics"]
    with mock.patch.dict(os.environ, {"QUADGYM_CACHE": "off"}):  # the per-point Hessian interpreted
        interpreted = lagrangian_hessian(
            point, seeds, structure.n_points, structure.n_controls, "interpreted"
        )
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", nlp["g"].numel())
    gamma = lam_f * nlp["f"] + ca.dot(lam_g, nlp["g"])
    whole = ca.Function(
        "whole",
        [nlp["x"], nlp["p"], lam_f, lam_g],
        [ca.triu(ca.hessian(gamma, nlp["x"])[0])],
        {"cse": True},
    )
    rng = np.random.default_rng(0)
    args = [
        ca.DM(rng.uniform(size=nlp["x"].numel())),
        ca.DM(rng.uniform(0.5, 1.5, size=nlp["p"].numel())),
        ca.DM(1.0),
        ca.DM(rng.normal(size=nlp["g"].numel())),
    ]
    functions = {
        SUMMED_COMPILED: transcription.derivatives["nlp_hess_l"],
        "summed, interpreted": interpreted,
        WHOLE_STRIDE: whole,
    }
    out = {}
    for label, function in functions.items():
        function.call(args)
        start = time.perf_counter()
        for _ in range(rounds):
            function.call(args)
        out[label] = 1000 * (time.perf_counter() - start) / rounds
    return out


def bench_polishing(template: Job, store: str, top: int) -> dict[str, dict]:
    """Re-solve the ``top`` best polishable solves of ``store`` with each linear solver."""
    m, c = template.morphology, template.condition
    solves = ResultStore(store)
    paths = [solves.solution_path(seed) for seed in top_polishable(solves.records(), top)]
    out = {}
    for name in LINEAR_SOLVERS:
        settings = template.settings.with_linear_solver(name)
        seconds, costs, valid = [], [], 0
        for path in paths:
            multipliers, stride = load_multipliers(path), load_stride(path)
            start = time.perf_counter()
            solution = refine(stride, m, c, POLISH_INTERVALS, settings, "error", multipliers)
            seconds.append(time.perf_counter() - start)
            validity = validate(solution, m, c, template.tolerances)
            valid += validity.valid
            costs.append(validity.cost.total if validity.valid else np.inf)
        out[name] = {"seconds": seconds, "costs": costs, "valid": valid}
    return out


def one_core_figures(records: list) -> dict:
    """Median and largest seconds per guess, median iterations, milliseconds per iteration
    (all guesses' seconds over all their iterations), valid fraction, best J_tot and the
    fraction of guesses ending valid within 5 % of it."""
    top = best(records)
    cost = top.cost_of_transport if top else float("nan")
    return {
        "median_s": float(np.median([r.seconds for r in records])),
        "max_s": float(np.max([r.seconds for r in records])),
        "median_iterations": float(np.median([r.iterations for r in records])),
        "ms_per_iteration": 1000
        * sum(r.seconds for r in records)
        / max(sum(r.iterations for r in records), 1),
        "valid_fraction": sum(r.valid for r in records) / len(records),
        "within_5_percent": sum(r.valid and r.cost_of_transport <= 1.05 * cost for r in records)
        / len(records),
        "best_cost_of_transport": cost,
    }


def ways(default: SolverSettings) -> dict[str, SolverSettings]:
    """The settings compared guess by guess, by label (linear solver, continuation): the
    default first (``default``: the ``fine`` continuation), then each other linear solver
    with the default's continuation, then the ``coarse`` continuation with the default's
    linear solver."""
    solver = default.linear_solver
    found = {f"{solver}, {DEFAULT_CONTINUATION} (default)": default}
    for name in LINEAR_SOLVERS:
        if name != solver:
            found[f"{name}, {DEFAULT_CONTINUATION}"] = default.with_linear_solver(name)
    found[f"{solver}, coarse"] = replace(default, stages=COARSE_STAGES)
    return found


def bench(name: str, guesses: int, jobs: int, polish: int, throughput_guesses: int) -> dict:
    p = preset(name)
    template = Job(p.morphology, p.condition(), seed=0, store="")
    settings = ways(template.settings)
    for s in settings.values():  # build each once, as a worker does
        for structure in s.structures():
            build_nlp(structure).solver()
    records: dict[str, list] = {label: [] for label in settings}
    with tempfile.TemporaryDirectory() as one, tempfile.TemporaryDirectory() as many:
        for seed in range(guesses):  # the settings interleaved guess by guess
            for i, (label, s) in enumerate(settings.items()):
                job = replace(template, seed=seed, store=f"{one}/{i}", settings=s)
                records[label].append(run_job(job))
        default = next(iter(records))
        polishing = bench_polishing(template, f"{one}/0", polish)
        n = max(guesses, throughput_guesses)
        more = range(guesses, n)  # one core, the default alone
        more_records = [run_job(replace(template, seed=seed, store=f"{one}/0")) for seed in more]
        one_core = sum(r.seconds for r in records[default] + more_records)
        start = time.perf_counter()
        multistart(replace(template, store=many), n, jobs=jobs, progress=False)
        all_cores = time.perf_counter() - start
    return {
        "preset": name,
        "guesses": guesses,
        "ways": {label: one_core_figures(r) for label, r in records.items()},
        "nlp": nlp_sizes(template.settings),
        "throughput_ratio": (one_core / all_cores),
        "throughput_guesses": n,
        "jobs": jobs,
        "polishing": polishing,
    }


def print_polishing(rows: list[dict], top: int) -> None:
    """The table of polishing re-solves of every preset's ``top`` best solves."""
    print(
        f"\nPolishing re-solves of the {top} best polishable solves of the one-core "
        "pass, each way in turn:\n"
    )
    print("| preset | linear solver | median s | J_tot per solve (inf: invalid) | valid |")
    print("| --- | --- | --- | --- | --- |")
    for r in rows:
        for label, p in r["polishing"].items():
            costs = ", ".join(f"{j:.4f}" for j in p["costs"])
            median = np.median(p["seconds"]) if p["seconds"] else float("nan")
            print(f"| {r['preset']} | {label} | {median:.1f} | {costs} | {p['valid']} |")
        mumps, qdldl = (
            np.median(r["polishing"][name]["seconds"] or [np.nan]) for name in ("mumps", "qdldl")
        )
        print(f"| {r['preset']} | ratio of medians, MUMPS / QDLDL | {mumps / qdldl:.1f} | | |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", action="append", help="preset(s); default dalmatian, labrador")
    parser.add_argument("--guesses", type=int, default=8)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--polish", type=int, default=3, help="solves re-solved each way")
    parser.add_argument(
        "--throughput-guesses",
        type=int,
        default=32,
        help="guesses of the throughput measurement (the first --guesses of them are the "
        "one-core pass's): a multistart's ratio, not that of its last guess's tail",
    )
    args = parser.parse_args()
    for name, least in (("guesses", 1), ("jobs", 1), ("polish", 0), ("throughput_guesses", 1)):
        if getattr(args, name) < least:
            flag = name.replace("_", "-")
            parser.error(f"--{flag} must be at least {least}, got {getattr(args, name)}")
    worker_build_seconds(cache=True)  # fills the cache if it is cold
    builds = {"cache": worker_build_seconds(True), "no cache": worker_build_seconds(False)}
    builds["forked"] = forked_worker_build_seconds(args.jobs)
    hessians = {n: hessian_milliseconds(n) for n in (8, 24)}
    rows = [
        bench(name, args.guesses, args.jobs, args.polish, args.throughput_guesses)
        for name in args.preset or ["dalmatian", "labrador"]
    ]
    print(
        f"\nOptimiser benchmark ({args.guesses} seeded guesses per preset, "
        f"{os.cpu_count()} cores, all stages, validation included)\n"
    )
    print(
        "| preset | settings | median s/guess | max s | "
        "median IPOPT iterations | ms per iteration | valid | valid within 5 % of the best | "
        "best J_tot |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        for label, w in r["ways"].items():
            print(
                f"| {r['preset']} | {label} | {w['median_s']:.2f} | {w['max_s']:.1f} | "
                f"{w['median_iterations']:.0f} | {w['ms_per_iteration']:.1f} | "
                f"{100 * w['valid_fraction']:.0f} % | "
                f"{100 * w['within_5_percent']:.0f} % | {w['best_cost_of_transport']:.4f} |"
            )
        (default, base), *others = r["ways"].items()
        for label, w in others:
            ratio = w["median_s"] / base["median_s"]
            row = f"| {r['preset']} | ratio of medians, {label} / {default} | {ratio:.2f} |"
            print(row + " | | | | | |")
    print(f"\nMultistart throughput, {args.jobs} cores / 1 core (default settings):")
    for r in rows:
        print(f"- {r['preset']}: {r['throughput_ratio']:.2f} ({r['throughput_guesses']} guesses)")
    if args.polish:
        print_polishing(rows, args.polish)
    print("\nHessian of the Lagrangian, ms per evaluation (relaxed stages' NLP):\n")
    print("| intervals | " + " | ".join(hessians[8]) + " | ratio, whole stride / default |")
    print("| --- |" + " --- |" * (len(hessians[8]) + 1))
    for n, times in hessians.items():
        values = " | ".join(f"{t:.3f}" for t in times.values())
        ratio = times[WHOLE_STRIDE] / times[SUMMED_COMPILED]
        print(f"| {n} | {values} | {ratio:.1f} |")
    print("\nNLP size per stage:", "; ".join(rows[0]["nlp"]))
    print(
        f"Solvers of every stage built in a fresh worker process: {builds['cache']:.2f} s with "
        f"the derivative cache, {builds['no cache']:.2f} s without "
        f"({builds['no cache'] / builds['cache']:.1f}x); a worker forked by the multistart "
        f"spends {builds['forked']:.3f} s on them before its first solve"
    )


if __name__ == "__main__":
    main()
