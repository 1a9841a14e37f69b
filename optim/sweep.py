"""Sweeps: the optimal gait over a grid of conditions, every solve kept in a resumable store.

A sweep is the product presets x speeds x c'_1D values (:func:`grid`), each condition solved
from the same seeded random guesses, then its best valid solves polished on a finer mesh, as
``quadgym solve`` does for one condition. Layout of a sweep folder::

    ROOT/
      sweep.json              the spec: guesses, seeds, solver and polishing settings,
                              tolerances, and for each condition its key, preset, morphology,
                              condition, c'_1 and T_hat
      sweep_summary.csv       one row per condition (columns: CSV_COLUMNS, below)
      conditions/<key>/       an ordinary results store (quadgym.optim.store), exactly what
                              ``quadgym solve --out`` writes: run.json, summary.json,
                              solves/, polished/

The key of a condition is :func:`quadgym.optim.store.condition_key` of its preset:
``<preset>/U<U'_H>_c1D<c'_1D>``, e.g. ``malinois/U0.300_c1D3.0e-03`` (numbers with more digits
where needed to read back exactly); a custom morphology appends its parameters to the preset's
name (``malinois_mF0.600_lH1.010_lF0.920/...``), a stride length other than the preset's
D'(U'_H) adds ``_D<D'>``.

All (condition, seed) solves of the sweep go into one task pool, seed by seed across the
conditions (so a partial sweep covers every condition evenly), then all polishing re-solves
into another: the cores stay busy to the end. Each result is written by the worker that solved
it (:mod:`quadgym.optim.backends`), atomically. Resuming: rerunning the same sweep skips every
stored solve and re-solve, so a kill loses nothing finished and repeats nothing. A sweep of other
conditions, settings, tolerances or polishing mesh in the same ROOT is refused; a larger
``guesses``, another ``first_seed`` or ``polish`` count extends the sweep (sweep.json is
updated).

CSV columns, one row per condition, named as everywhere (docs/names.md): key, preset, the
morphology (fore_mass m'_F, hind_leg_length l'_Hmax, fore_leg_length l'_Fmax), the condition
(speed U'_H, stride_length D', force_rate_coefficient c'_1 as used, and
force_rate_coefficient_dalmatian c'_1D), guesses and valid_guesses (solves stored, valid ones),
then the pseudo-global optimum's :data:`quadgym.optim.record.ENTRY_COLUMNS` (its seed, folder,
mesh, cost_of_transport J_tot of Eq 19 and its parts, gait class and mechanics, lags, duty
factors, GRF humps, stiffness and contact threshold), empty where a condition has no valid
solution.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from tqdm import tqdm

from quadgym.checks import check_range
from quadgym.morphology import DALMATIAN_FORCE_RATE_COEFFICIENT, Condition, Morphology, preset
from quadgym.optim.backends import Backend
from quadgym.optim.job import Job, run_job
from quadgym.optim.multistart import write_summary
from quadgym.optim.polish import POLISH_INTERVALS, PolishJob, polish_jobs, run_polish
from quadgym.optim.record import ENTRY_COLUMNS
from quadgym.optim.solve import SolverSettings
from quadgym.optim.store import (
    CONDITIONS,
    ResultStore,
    RunDescription,
    atomic_write,
    condition_key,
)
from quadgym.optim.summary import Summary
from quadgym.optim.validate import Tolerances
from quadgym.tables import csv_text

__all__ = [
    "CSV_COLUMNS",
    "SweepPoint",
    "SweepSpec",
    "grid",
    "parse_list",
    "parse_speeds",
    "run_sweep",
]

CSV_COLUMNS = (
    "key",
    "preset",
    "fore_mass",
    "hind_leg_length",
    "fore_leg_length",
    "speed",
    "stride_length",
    "force_rate_coefficient",
    "force_rate_coefficient_dalmatian",
    "guesses",
    "valid_guesses",
    *ENTRY_COLUMNS,
)

#: sweep.json entries that may change between runs of one sweep: they extend it.
_EXTENDABLE = ("guesses", "first_seed", "polish")


@dataclass(frozen=True)
class SweepPoint:
    """One condition of a sweep.

    Attributes:
        preset: name of the Table 2 preset it was built from (:data:`quadgym.PRESETS`).
        morphology: the morphology solved: the preset's or a custom one.
        condition: speed U'_H, stride length D' and force-rate coefficient.
    """

    preset: str
    morphology: Morphology
    condition: Condition

    def __post_init__(self):
        preset(self.preset)  # a known name, or an error listing them

    @property
    def key(self) -> str:
        """Folder of the condition below ``ROOT/conditions/``: stable and readable
        (:func:`quadgym.optim.store.condition_key`)."""
        return condition_key(self.morphology, self.condition, self.preset)

    def as_dict(self) -> dict:
        """The point's entry in sweep.json."""
        m, c = self.morphology, self.condition
        return {
            "key": self.key,
            "preset": self.preset,
            "morphology": asdict(m),
            "condition": asdict(c),
            "force_rate_coefficient": c.force_rate_coefficient(m),
            "t_hat": c.t_hat(m),
        }


def grid(
    presets: Sequence[str],
    speeds: Sequence[float] | None = None,
    c1d: Sequence[float] = (DALMATIAN_FORCE_RATE_COEFFICIENT,),
    morphology: Mapping[str, float] | None = None,
) -> tuple[SweepPoint, ...]:
    """The conditions presets x speeds x c'_1D values, in that order.

    Args:
        presets: Table 2 preset names; each supplies a morphology and the stride length
            D'(U'_H) (fixed for the single-speed presets, 1.04 + 1.36 U'_H for malinois).
        speeds: U'_H values; ``None``: each preset's measured speed.
        c1d: c'_1D values (force-rate coefficient at the Dalmatian's T_hat, scaled to
            c'_1 = c'_1D T_hat_D / T_hat).
        morphology: :class:`Morphology` fields to set in every preset's morphology (a custom
            morphology), e.g. ``{"fore_mass": 0.6}``.
    """
    for name, values in (("presets", presets), ("speeds", speeds), ("c1d", c1d)):
        if values is not None and len(values) == 0:
            raise ValueError(f"{name} must hold at least one value")
    points = []
    for name in presets:
        base = preset(name)
        body = replace(base.morphology, **(morphology or {}))
        for speed in [base.speed] if speeds is None else speeds:
            for value in c1d:
                condition = base.condition(speed, force_rate_coefficient_dalmatian=value)
                points.append(SweepPoint(name, body, condition))
    return tuple(points)


def _check_count(name: str, value: int, low: int) -> None:
    if not (isinstance(value, int) and not isinstance(value, bool) and value >= low):
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")


@dataclass(frozen=True)
class SweepSpec:
    """A sweep: conditions x seeded random guesses, with solver and polishing settings.

    Attributes:
        points: the conditions (:func:`grid`), with distinct keys; at least one.
        guesses: random guesses per condition, >= 1.
        first_seed: seed of the first guess, >= 0; guess i uses ``first_seed + i`` in every
            condition.
        settings: solver settings of the multistart (its mesh: ``SolverSettings.with_mesh``).
        polish: how many of each condition's lowest-cost valid solves are re-solved on
            ``polish_intervals`` mesh intervals (>= 2), >= 0 (0: no polishing).
        tolerances: validity thresholds.
        contact_threshold: force above which a limb is in contact, for the gait readout
            [m g], in (0, 10).
    """

    points: tuple[SweepPoint, ...]
    guesses: int = 8
    first_seed: int = 0
    settings: SolverSettings = field(default_factory=SolverSettings)
    polish: int = 5
    polish_intervals: int = POLISH_INTERVALS
    tolerances: Tolerances = field(default_factory=Tolerances)
    contact_threshold: float = 0.01

    def __post_init__(self):
        object.__setattr__(self, "points", tuple(self.points))
        if not self.points:
            raise ValueError("a sweep needs at least one condition")
        keys = [p.key for p in self.points]
        twice = sorted({k for k in keys if keys.count(k) > 1})
        if twice:
            raise ValueError(f"the conditions of a sweep must differ; given twice: {twice}")
        _check_count("guesses", self.guesses, 1)
        _check_count("first_seed", self.first_seed, 0)
        _check_count("polish", self.polish, 0)
        _check_count("polish_intervals", self.polish_intervals, 2)
        check_range("contact_threshold (m g)", self.contact_threshold, 0.0, 10.0)

    @property
    def seeds(self) -> range:
        return range(self.first_seed, self.first_seed + self.guesses)

    def job(self, point: SweepPoint, root: str | Path) -> Job:
        """The job template of ``point`` (seed ``first_seed``), storing to its folder."""
        return Job(
            point.morphology,
            point.condition,
            seed=self.first_seed,
            store=str(Path(root).resolve() / CONDITIONS / point.key),
            settings=self.settings,
            tolerances=self.tolerances,
            contact_threshold=self.contact_threshold,
        )

    def as_dict(self) -> dict:
        """sweep.json: the spec in JSON types."""
        spec = {
            "guesses": self.guesses,
            "first_seed": self.first_seed,
            "polish": self.polish,
            "polish_intervals": self.polish_intervals,
            "mesh": [stage.intervals for stage in self.settings.stages],
            "settings": repr(self.settings),
            "tolerances": asdict(self.tolerances),
            "contact_threshold": self.contact_threshold,
            "conditions": [p.as_dict() for p in self.points],
        }
        return json.loads(json.dumps(spec))


# -- command-line syntax -----------------------------------------------------------------------
def parse_list(flag: str, text: str, kind: type = float) -> list:
    """Comma-separated values (``"0.3,0.5"``) of ``kind``; errors name ``flag``."""
    items = [item.strip() for item in text.split(",")]
    if not any(items):
        raise ValueError(f"{flag} must list at least one value, got {text!r}")
    try:
        return [kind(item) for item in items if item]
    except ValueError:
        raise ValueError(
            f"{flag} must be a comma-separated list of {kind.__name__} values, got {text!r}"
        ) from None


def parse_speeds(text: str, flag: str = "--speeds") -> list[float]:
    """U'_H values: a comma list, or ``start:stop:step`` with ``stop`` included when on the grid.

    ``"0.3:2.8:0.125"`` gives the 21 speeds 0.3, 0.425, ..., 2.8 (rounded to 12 decimals, so
    that they read as written).
    """
    if ":" not in text:
        return parse_list(flag, text)
    syntax = f"{flag} must be a comma list or start:stop:step with step > 0, got {text!r}"
    try:
        start, stop, step = (float(part) for part in text.split(":"))
    except ValueError:
        raise ValueError(syntax) from None
    if not all(math.isfinite(v) for v in (start, stop, step)) or step <= 0 or stop < start:
        raise ValueError(syntax)
    count = math.floor((stop - start) / step + 1e-9) + 1
    return [round(start + i * step, 12) for i in range(count)]


# -- running a sweep ---------------------------------------------------------------------------
def _solve(job: Job) -> dict:
    """Pool task: one multistart solve, and the store it went to."""
    return {"store": job.store, "record": run_job(job)}


def _polish(task: PolishJob) -> dict:
    """Pool task: one polishing re-solve, and the store it went to."""
    return {"store": task.job.store, "record": run_polish(task)}


def _check_spec(spec: SweepSpec, root: Path) -> None:
    """Write sweep.json on first use; refuse another sweep in the same folder."""
    path, new = root / "sweep.json", spec.as_dict()
    if path.exists():
        stored = json.loads(path.read_text())
        fixed = {k: v for k, v in stored.items() if k not in _EXTENDABLE}
        if fixed != {k: v for k, v in new.items() if k not in _EXTENDABLE}:
            raise ValueError(
                f"out folder {root} holds a different sweep (see {path}: other conditions, "
                "settings, tolerances or polishing mesh); choose another --out or delete it"
            )
        if stored == new:
            return
    ResultStore(root).write_json(path, new)


def run_sweep(
    spec: SweepSpec,
    root: str | Path,
    backend: str = "local",
    jobs: int = 1,
    progress: bool = True,
    address: str | None = None,
) -> list[dict]:
    """Solve, polish and summarise every condition of ``spec`` into ``root``, resumably.

    Args:
        spec: the sweep.
        root: the sweep folder (layout: module docstring). With the ray backend on a
            cluster it must be on a filesystem shared by every node.
        backend: ``"local"`` or ``"ray"`` (:class:`quadgym.optim.backends.Backend`).
        jobs: local worker processes, or CPUs of a local Ray instance, >= 1.
        progress: show progress bars.
        address: Ray cluster address (``"HOST:6379"``); ``None``: a local Ray instance.

    Returns:
        The rows of sweep_summary.csv (dicts keyed by :data:`CSV_COLUMNS`), one per condition.
    """
    pool = Backend(backend, jobs, address)
    root = Path(root)
    _check_spec(spec, root)
    templates = [spec.job(point, root) for point in spec.points]
    for template in templates:
        ResultStore(template.store).check_run(RunDescription.of(template))
    done = {t.store: ResultStore(t.store).completed() for t in templates}
    tasks = [replace(t, seed=s) for s in spec.seeds for t in templates if s not in done[t.store]]
    total = len(templates) * spec.guesses
    with pool.open() as run:
        with tqdm(
            total=total,
            initial=total - len(tasks),
            desc="sweep",
            unit="solve",
            disable=not progress,
        ) as bar:

            def solved(result: dict) -> None:
                write_summary(ResultStore(result["store"]))
                bar.update()

            run(_solve, tasks, solved)
        todo = [p for t in templates for p in polish_jobs(t, spec.polish, spec.polish_intervals)]
        with tqdm(total=len(todo), desc="polishing", unit="solve", disable=not progress) as bar:
            run(_polish, todo, lambda result: bar.update())
    rows = [
        _row(point, write_summary(ResultStore(t.store)))
        for point, t in zip(spec.points, templates, strict=True)
    ]
    _write_csv(root / "sweep_summary.csv", rows)
    return rows


def _row(point: SweepPoint, summary: Summary) -> dict:
    """The sweep_summary.csv row of one condition (its optimum: ``summary.best``)."""
    m, c = point.morphology, point.condition
    best = summary.best.row() if summary.best else dict.fromkeys(ENTRY_COLUMNS)
    return {
        "key": point.key,
        "preset": point.preset,
        "fore_mass": m.fore_mass,
        "hind_leg_length": m.hind_leg_length,
        "fore_leg_length": m.fore_leg_length,
        "speed": c.speed,
        "stride_length": c.stride_length,
        "force_rate_coefficient": c.force_rate_coefficient(m),
        "force_rate_coefficient_dalmatian": c.force_rate_coefficient_dalmatian,
        "guesses": summary.guesses,
        "valid_guesses": summary.valid_guesses,
        **best,
    }


def _write_csv(path: Path, rows: list[dict]) -> None:
    """Write ``rows`` as CSV atomically (None as an empty cell)."""
    text = csv_text(rows, CSV_COLUMNS)
    atomic_write(path, lambda tmp: tmp.write_text(text))
