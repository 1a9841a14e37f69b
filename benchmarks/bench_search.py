"""Benchmark of the search at held-out conditions: how fast each method reaches the best known.

Run from the repository root:

    python benchmarks/bench_search.py                          # bodies A and B
    python benchmarks/bench_search.py --conditions walk-a --reference-guesses 100 --guesses 40

A search is judged by the **time to come within 1 % of the best known optimum** at conditions
that no grid, preset or tuning of this project contains, not by seconds per guess. The held-out
conditions (:data:`HELD_OUT`) are three bodies off the Table 2 presets, inside the general
proposer's ranges (m'_F 0.55-0.70, l'_Hmax 0.80-1.10, l'_Fmax 0.70-1.05), each at a walking and
a running speed between the grid points of the Malinois study (U'_H 0.3, 0.425, ..., 2.8), and
the Malinois body at U'_H 0.5; the stride length is the stride relation's, D' = 1.04 + 1.36
U'_H. The default runs those of bodies A and B; ``walk-c``, ``run-c`` and ``malinois-0.5`` are
for checking a choice made on them.

At each condition it solves, into a resumable store under ``--out``:

- ``--reference-guesses`` seeded random guesses with the ``fine`` continuation (the paper's
  stages, every one on the final mesh: the slowest per solve), and ``--guesses`` with each
  other continuation of ``--continuations`` (the same seeds; ``fine@8,24,24,24`` is the fine
  continuation with stage 1 on 8 intervals, which tells which stage's mesh sends the guesses to
  few basins);
- the warm starts of the portfolio's other methods (:mod:`quadgym.train.portfolio`: the gait
  templates and the proposer) with each continuation's warm stages;
- polishing re-solves of the best valid solves of every store.

The row ``random, not refined`` counts the random guesses whose solve passed only after its mesh
was refined (:func:`quadgym.optim.job.refine_mesh`) as rejected, as they are where solves
failing discretisation checks alone are not refined.

The **best known** is the lowest valid J_tot over all of these solves on their own meshes (24
intervals, or the error-refined mesh of a solve that needed it); the polished best is printed
beside it. Per continuation and method it prints: solves, valid fraction, the share of solves in
the largest basin (valid optima whose J_tot lie within 0.1 % of each other, chained), the
fraction of solves within 1 % and 5 % of the best known, the median seconds per solve (wall time
of one worker's job, validation and mesh refinement included) and the **seconds to within 1 %**:
the wall time on ``--jobs`` workers until the first solve within 1 % of the best known
completes, each worker taking the next solve when free, as the median over
``--orders`` shuffled orders of the random guesses, the warm starts (few and deterministic)
interleaved with them in their order, the proposer's first, as ``quadgym solve`` solves them;
"never" where no solve of the sample reaches it. The rows ``portfolio`` are the default search
(random guesses with the proposer's and the templates' warm starts) and ``random`` the paper's
method alone; the default
``quadgym solve`` is ``portfolio`` with the ``fine-relaxed`` continuation.

Timings are of this machine while the benchmark runs (every solve on ``--jobs`` workers); compare
rows of one run only. The table is written to ``OUT/search.md`` and ``OUT/search.csv``.
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from quadgym.morphology import SPEED_STRIDE_RELATION, Condition, Morphology, preset
from quadgym.optim.gait_search import problem_job
from quadgym.optim.multistart import interleave, multistart, solve_guesses
from quadgym.optim.polish import POLISH_INTERVALS
from quadgym.optim.polish import polish as polish_store
from quadgym.optim.record import SolveRecord
from quadgym.optim.solve import CONTINUATIONS, SolverSettings
from quadgym.optim.store import ResultStore, RunDescription
from quadgym.train.portfolio import PROPOSALS, TEMPLATES, portfolio_warm_starts


@dataclass(frozen=True)
class HeldOut:
    """A condition none of the project's grids, presets or tunings contains."""

    name: str
    morphology: Morphology
    speed: float

    @property
    def condition(self) -> Condition:
        return Condition(speed=self.speed, stride_length=SPEED_STRIDE_RELATION(self.speed))


_BODY_A = Morphology(fore_mass=0.60, hind_leg_length=0.95, fore_leg_length=0.85)
_BODY_B = Morphology(fore_mass=0.67, hind_leg_length=1.05, fore_leg_length=0.98)
_BODY_C = Morphology(fore_mass=0.57, hind_leg_length=0.88, fore_leg_length=0.75)
HELD_OUT = {
    c.name: c
    for c in (
        HeldOut("walk-a", _BODY_A, 0.45),
        HeldOut("run-a", _BODY_A, 1.60),
        HeldOut("walk-b", _BODY_B, 0.60),
        HeldOut("run-b", _BODY_B, 2.30),
        HeldOut("walk-c", _BODY_C, 0.35),
        HeldOut("run-c", _BODY_C, 1.10),
        HeldOut("malinois-0.5", preset("malinois").morphology, 0.50),
    )
}
#: Valid optima whose J_tot lie within this fraction of each other are one basin.
BASIN = 1e-3
#: Fractions of the best known that count as reached.
WITHIN = (0.01, 0.05)


def schedule(name: str) -> SolverSettings:
    """The settings of a continuation given as ``NAME`` (a key of
    :data:`quadgym.optim.solve.CONTINUATIONS`) or ``NAME@N1,N2,N3,N4`` (its stages on these
    mesh intervals, to find which stage's mesh decides the basins)."""
    base, _, mesh = name.partition("@")
    settings = SolverSettings(stages=CONTINUATIONS[base])
    return settings.with_mesh(tuple(int(n) for n in mesh.split(","))) if mesh else settings


def seconds_to_target(durations: list[float], hits: list[bool], jobs: int) -> float:
    """Wall time on ``jobs`` workers, solving in order, until the first hit completes (inf if
    none does)."""
    free = [0.0] * jobs
    first = math.inf
    for duration, hit in zip(durations, hits, strict=True):
        worker = int(np.argmin(free))
        start = free[worker]
        if start >= first:
            break
        free[worker] = start + duration
        if hit:
            first = min(first, free[worker])
    return first


def median_seconds(
    warm: list[SolveRecord], random: list[SolveRecord], target: float, jobs: int, orders: int
) -> float:
    """Median over shuffled orders of ``random`` of :func:`seconds_to_target`, the warm starts
    interleaved with them in their order as :func:`quadgym.optim.gait_search.search_gait`
    solves them (:func:`quadgym.optim.multistart.interleave`)."""
    rng = np.random.default_rng(0)
    times = []
    for _ in range(orders):
        order = interleave([random[i] for i in rng.permutation(len(random))], warm)
        hits = [r.valid and r.cost_of_transport <= target for r in order]
        times.append(seconds_to_target([r.seconds for r in order], hits, jobs))
    return float(np.median(times))


def largest_basin(records: list[SolveRecord]) -> int:
    """Solves in the most populated basin: valid J_tot chained within :data:`BASIN`."""
    costs = sorted(r.cost_of_transport for r in records if r.valid)
    if not costs:
        return 0
    sizes, run = [], 1
    for low, high in zip(costs, costs[1:], strict=False):
        if high <= low * (1 + BASIN):
            run += 1
        else:
            sizes.append(run)
            run = 1
    return max([*sizes, run])


def without_refinement(record: SolveRecord, stages: int) -> SolveRecord:
    """``record`` as it would be without the mesh refinement of :func:`quadgym.optim.job.run_job`:
    a refined solve (a stage report after the continuation's ``stages``) counts as rejected."""
    if any(report.stage > stages for report in record.stages):
        return replace(record, validity=replace(record.validity, valid=False))
    return record


def _row(condition, continuation, method, warm, random, best_known, jobs, orders) -> dict:
    records = warm + random
    n = len(records)
    row = {
        "condition": condition,
        "continuation": continuation,
        "method": method,
        "solves": n,
        "valid": sum(r.valid for r in records) / n if n else math.nan,
        "largest_basin": largest_basin(records) / n if n else math.nan,
    }
    for within in WITHIN:
        hits = sum(r.valid and r.cost_of_transport <= best_known * (1 + within) for r in records)
        row[f"within_{round(within * 100)}pct"] = hits / n if n else math.nan
    row["median_seconds_per_solve"] = statistics.median(r.seconds for r in records) if n else 0
    row["seconds_to_1pct"] = median_seconds(warm, random, best_known * 1.01, jobs, orders)
    valid = [r for r in records if r.valid]
    top = min(valid, key=lambda r: r.cost_of_transport, default=None)
    row["best"] = top.cost_of_transport if top else math.nan
    row["best_gait"] = top.gait.gait if top else "none"
    return row


def run_condition(held: HeldOut, args) -> list[dict]:
    """Solve every store of one condition (resumably) and return its rows."""
    root = args.out / held.name
    m, c = held.morphology, held.condition
    warm_guesses, notes = portfolio_warm_starts(m, c, templates=TEMPLATES, proposals=PROPOSALS)
    stores: dict[tuple[str, str], Path] = {}
    for name in args.continuations:
        settings = schedule(name)
        job = problem_job(m, c, root / name / "random", settings)
        count = args.reference_guesses if name == "fine" else args.guesses
        multistart(job, count, jobs=args.jobs, progress=not args.no_progress)
        stores[name, "random"] = root / name / "random"
        for method, guesses in warm_guesses.items():
            store = str(root / name / method)
            ResultStore(store).check_run(
                RunDescription.of(
                    replace(job, store=store, settings=settings.warm()),
                    method=method,
                    warm_starts=len(guesses),
                )
            )
            solve_guesses(replace(job, store=store), dict(enumerate(guesses)), args.jobs)
            stores[name, method] = root / name / method
    records = {key: ResultStore(path).records() for key, path in stores.items()}
    valid = [r.cost_of_transport for rs in records.values() for r in rs if r.valid]
    best_known = min(valid, default=math.nan)
    polished = math.nan
    if args.polish:
        for (name, _), path in stores.items():
            job = problem_job(m, c, path, schedule(name))
            polish_store(job, top=args.polish, intervals=POLISH_INTERVALS, jobs=args.jobs)
        again = [r for p in stores.values() for r in ResultStore(p).polished.records()]
        polished = min((r.cost_of_transport for r in again if r.valid), default=math.nan)
    rows = []
    for name in args.continuations:
        random = records[name, "random"]
        warm = [r for method in warm_guesses for r in records[name, method]]
        stages = len(schedule(name).stages)
        unrefined = [without_refinement(r, stages) for r in random]
        for method, w, rnd in (
            ("random, not refined", [], unrefined),
            ("random", [], random),
            *((method, records[name, method], []) for method in warm_guesses),
            ("portfolio", warm, random),
        ):
            row = _row(held.name, name, method, w, rnd, best_known, args.jobs, args.orders)
            row["best_known"], row["polished_best"] = best_known, polished
            row["note"] = notes.get(method, "")
            rows.append(row)
    return rows


COLUMNS = (
    "condition",
    "continuation",
    "method",
    "solves",
    "valid",
    "largest_basin",
    "within_1pct",
    "within_5pct",
    "median_seconds_per_solve",
    "seconds_to_1pct",
    "best",
    "best_gait",
    "best_known",
    "polished_best",
    "note",
)


def _cell(value) -> str:
    if isinstance(value, float):
        if math.isinf(value):
            return "never"
        return "" if math.isnan(value) else f"{value:.3g}" if abs(value) < 1 else f"{value:.1f}"
    return str(value)


def write(rows: list[dict], out: Path) -> str:
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "search.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + " --- |" * len(COLUMNS)]
    lines += ["| " + " | ".join(_cell(row[c]) for c in COLUMNS) + " |" for row in rows]
    text = "\n".join(lines) + "\n"
    (out / "search.md").write_text(text)
    return text


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--conditions",
        default="walk-a,run-a,walk-b,run-b",
        help=f"held-out conditions, among {', '.join(HELD_OUT)}",
    )
    parser.add_argument(
        "--continuations",
        default="coarse;fine;fine-relaxed",
        help="continuations to run, ';'-separated: names, or NAME@N1,N2,N3,N4 for its stages on "
        "other meshes (e.g. 'fine;fine@8,24,24,24;fine@24,8,16,24')",
    )
    parser.add_argument(
        "--reference-guesses", type=int, default=100, help="random guesses of the fine one"
    )
    parser.add_argument("--guesses", type=int, default=40, help="random guesses per other one")
    parser.add_argument("--polish", type=int, default=2, help="polished solves per store")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--orders", type=int, default=200, help="shuffled orders per median")
    parser.add_argument("--out", type=Path, default=Path("runs/bench-search"))
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    args.continuations = [n.strip() for n in args.continuations.split(";")]
    unknown = [n for n in args.continuations if n.partition("@")[0] not in CONTINUATIONS]
    if unknown:
        parser.error(f"--continuations must be among {sorted(CONTINUATIONS)}, got {unknown}")
    names = [n.strip() for n in args.conditions.split(",")]
    unknown = [n for n in names if n not in HELD_OUT]
    if unknown:
        parser.error(f"--conditions must be among {sorted(HELD_OUT)}, got {unknown}")
    rows = []
    for name in names:
        rows += run_condition(HELD_OUT[name], args)
        print(write(rows, args.out), flush=True)


if __name__ == "__main__":
    main()
