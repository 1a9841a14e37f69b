"""A results store read as a table: every valid local optimum of every condition.

A store is either a sweep (``ROOT/sweep.json`` listing its conditions, one ordinary store folder
per condition at ``ROOT/conditions/<key>/``) or the folder of one ``quadgym solve`` run, read as a
one-condition sweep. Of each condition every valid local optimum is a row of the table
(:class:`Optimum`), taken from ``refined/`` where that seed was re-solved validly on the finer
mesh and from ``solves/`` otherwise. The best of a condition (its pseudo-global optimum) is chosen
as ``quadgym.optim.summary.summarise`` chooses it: the refined row of lowest J_tot (Eq 19) if there
is one, else the row of lowest J_tot; each row's relative cost is J_tot / J_tot of that best (an
unrefined row can read below 1 where the coarse mesh under-estimates J_tot).

Stores written by older versions are read as far as they go: a missing ``refined/``, run.json or
solution file, or a record lacking a field, leaves the affected values empty (``None``) and is
listed in :attr:`StoreTable.notes`. Only this layout is relied on, not ``optim``'s code.

Units: phase lags and duty factors are fractions of the stride, U'_H = U / sqrt(g l_Hmax)
(Eq 28), D' in l_B, J_tot per body weight and distance (dimensionless), c'_1D as in
:class:`~quadgym.morphology.Condition`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from quadgym.morphology import (
    DALMATIAN_FORCE_RATE_COEFFICIENT,
    DALMATIAN_T_HAT,
    PRESETS,
    Condition,
    Morphology,
)

__all__ = [
    "OPTIMUM_COLUMNS",
    "RUNS",
    "WALKS",
    "ConditionRun",
    "Optimum",
    "StoreTable",
    "load_store",
    "paper_dalmatian",
    "paper_malinois",
]

#: Hildebrand classes of a four-beat symmetrical walk and of a two-beat run (``quadgym.gait``).
WALKS = ("lateral couplets", "singlefoot", "diagonal couplets")
RUNS = ("trot", "pace")


# -- the table ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class ConditionRun:
    """One condition of a store: its problem and how many solves it holds.

    Attributes:
        key: the condition's name (its sweep key, or a single run's folder name).
        folder: its store folder.
        preset: the Table 2 case (``quadgym.PRESETS`` name) whose morphology it uses, else None.
        morphology, condition: the stored :class:`~quadgym.morphology.Morphology` and
            :class:`~quadgym.morphology.Condition` fields; empty when the store lacks them.
        guesses: records in ``solves/``; valid: of them valid; refined: records in ``refined/``.
    """

    key: str
    folder: Path
    preset: str | None
    morphology: dict = field(default_factory=dict)
    condition: dict = field(default_factory=dict)
    guesses: int = 0
    valid: int = 0
    refined: int = 0

    @property
    def speed(self) -> float | None:
        """U'_H (Eq 28)."""
        return self.condition.get("speed")

    @property
    def stride_length(self) -> float | None:
        """D' [l_B]."""
        return self.condition.get("stride_length")

    @property
    def c1d(self) -> float | None:
        """c'_1D; for a condition given c'_1 directly, its equivalent c'_1 T_hat / T_hat_D."""
        override = self.condition.get("force_rate_coefficient_override")
        if override is None:
            return self.condition.get("force_rate_coefficient_dalmatian")
        try:
            t_hat = Condition(**self.condition).t_hat(Morphology(**self.morphology))
        except (TypeError, ValueError):
            return None
        return override * t_hat / DALMATIAN_T_HAT


@dataclass(frozen=True)
class Optimum:
    """One valid local optimum: a row of the report's table.

    Attributes:
        condition: its :attr:`ConditionRun.key`; preset, speed (U'_H), stride_length (D'),
            c1d (c'_1D): of that condition.
        seed: the random guess it came from; folder: "refined" or "solves", the record used;
            mesh_intervals: that solve's mesh.
        cost: J_tot (Eq 19); relative_cost: J_tot / J_tot of the condition's best;
            cost_above_best: J_tot minus it (the paper's Fig 9 colour); best: whether it is the
            condition's pseudo-global optimum.
        work, force_rate: the two parts of J_tot (Eq 17, 18); force_rate_share: force_rate / J_tot.
        gait: Hildebrand class (``quadgym.gait.GaitSummary``); mechanics: "walk" or "run".
        hind_lag, pair_lag, fore_lag: HL, PL, FL after the left/right transformation;
            raw_pair_lag, raw_fore_lag: PL and FL as the optimiser labelled the limbs (Fig 9);
            forelimbs_swapped: whether the transformation swapped LF and RF.
        duty_lh, duty_rh, duty_lf, duty_rf: duty factors; humps_fore, humps_hind: GRF humps;
            stiffness_fore, stiffness_hind: apparent stiffness k' [m g]; threshold: the contact
            threshold of the gait readout [m g].
        solution: path of its solution file (.npz), None if absent.
    """

    condition: str
    preset: str | None
    speed: float | None
    stride_length: float | None
    c1d: float | None
    seed: int
    folder: str
    mesh_intervals: int | None
    cost: float
    relative_cost: float = math.nan
    cost_above_best: float = math.nan
    best: bool = False
    work: float | None = None
    force_rate: float | None = None
    force_rate_share: float | None = None
    gait: str | None = None
    mechanics: str | None = None
    hind_lag: float | None = None
    pair_lag: float | None = None
    fore_lag: float | None = None
    raw_pair_lag: float | None = None
    raw_fore_lag: float | None = None
    forelimbs_swapped: bool | None = None
    duty_lh: float | None = None
    duty_rh: float | None = None
    duty_lf: float | None = None
    duty_rf: float | None = None
    humps_fore: int | None = None
    humps_hind: int | None = None
    stiffness_fore: float | None = None
    stiffness_hind: float | None = None
    threshold: float | None = None
    solution: str | None = None

    @property
    def duty_hind(self) -> float | None:
        """Mean duty factor of the hindlimbs (Table 2's DFh)."""
        return _mean(self.duty_lh, self.duty_rh)

    @property
    def duty_fore(self) -> float | None:
        """Mean duty factor of the forelimbs (Table 2's DFf)."""
        return _mean(self.duty_lf, self.duty_rf)

    @property
    def duty_mean(self) -> float | None:
        """Mean duty factor of all four limbs (Fig 8A)."""
        return _mean(self.duty_lh, self.duty_rh, self.duty_lf, self.duty_rf)

    def as_row(self) -> dict:
        """The CSV row: every field, then the mean duty factors (:data:`OPTIMUM_COLUMNS`)."""
        return {name: getattr(self, name) for name in OPTIMUM_COLUMNS}


#: Columns of :meth:`Optimum.as_row`, the report's optima.csv.
OPTIMUM_COLUMNS = [f.name for f in fields(Optimum)] + ["duty_hind", "duty_fore", "duty_mean"]


def _mean(*values: float | None) -> float | None:
    return None if any(v is None for v in values) else float(np.mean(values))


@dataclass(frozen=True)
class StoreTable:
    """A store read for reporting: its conditions and every valid local optimum.

    Attributes:
        root: the store folder; kind: "sweep" or "single run".
        conditions: in the store's order; optima: by condition, then seed.
        notes: what was missing or unreadable and how it was treated.
    """

    root: Path
    kind: str
    conditions: tuple[ConditionRun, ...]
    optima: tuple[Optimum, ...]
    notes: tuple[str, ...] = ()

    def of(self, key: str) -> list[Optimum]:
        """The valid optima of condition ``key``."""
        return [o for o in self.optima if o.condition == key]

    def best(self, key: str) -> Optimum | None:
        """The pseudo-global optimum of condition ``key``, None if it has no valid optimum."""
        return next((o for o in self.optima if o.condition == key and o.best), None)

    def force_rate_sweep(self) -> list[ConditionRun]:
        """Conditions of one problem that differ only in c'_1D, by c'_1D (Fig 3-4).

        Only conditions with a valid optimum count; a group needs two c'_1D values or more. The
        paper's case (:func:`paper_dalmatian`) is preferred, then the largest group; [] if none.
        """
        return self._group(
            lambda c: (_morphology_key(c), c.speed, c.stride_length),
            lambda c: c.c1d,
            paper_dalmatian,
        )

    def speed_sweep(self) -> list[ConditionRun]:
        """Conditions of one morphology and c'_1D at two speeds or more, by speed (Fig 8-10).

        The paper's case (:func:`paper_malinois`) is preferred, then the largest group; [] if
        none.
        """
        return self._group(lambda c: (_morphology_key(c), c.c1d), lambda c: c.speed, paper_malinois)

    def table2_cases(self) -> list[ConditionRun]:
        """The conditions that are Fig 5's cases, in Table 2's order.

        A case is a single-speed Table 2 preset (ridgeback_mix, dalmatian, labrador) at its
        measured U'_H and D' with c'_1D = 3e-3 ("All optimizations use c'_1D = 3E-3", Fig 5
        caption), with a valid optimum; the first such condition of each preset.
        """
        cases = []
        for name in ("ridgeback_mix", "dalmatian", "labrador"):
            p = PRESETS[name]
            match = [
                c
                for c in self.conditions
                if c.preset == name
                and self.best(c.key)
                and _close(c.speed, p.speed)
                and _close(c.stride_length, p.stride(p.speed))
                and _close(c.c1d, DALMATIAN_FORCE_RATE_COEFFICIENT)
            ]
            cases += match[:1]
        return cases

    def _group(self, key, value, prefer) -> list[ConditionRun]:
        """The group of conditions with equal ``key`` and two ``value`` values or more, sorted
        by ``value``: the first for which ``prefer(group)`` holds, else the largest."""
        groups: dict[tuple, list[ConditionRun]] = {}
        for c in self.conditions:
            if value(c) is not None and self.best(c.key):
                groups.setdefault(key(c), []).append(c)
        usable = [g for g in groups.values() if len({round(value(c), 12) for c in g}) >= 2]
        if not usable:
            return []
        chosen = max(usable, key=lambda g: (prefer(g), len(g)))
        return sorted(chosen, key=value)


def _close(a: float | None, b: float, rel: float = 1e-6) -> bool:
    return a is not None and abs(a - b) <= rel * abs(b)


def _morphology_key(c: ConditionRun) -> tuple:
    names = ("fore_mass", "hind_leg_length", "fore_leg_length")
    return tuple(round(float(c.morphology.get(n, math.nan)), 9) for n in names)


# -- loading -----------------------------------------------------------------------------------
def _preset_of(morphology: dict) -> str | None:
    """The Table 2 preset whose normalised morphology equals ``morphology``, if any."""
    names = ("fore_mass", "hind_leg_length", "fore_leg_length")
    for name, p in PRESETS.items():
        if all(_close(morphology.get(n), getattr(p.morphology, n)) for n in names):
            return name
    return None


def _read_json(path: Path, notes: list[str]) -> dict | None:
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as err:
        notes.append(f"{path}: unreadable ({err}), skipped")
        return None


def _records(folder: Path, notes: list[str]) -> dict[int, tuple[dict, Path | None]]:
    """Records of one store subfolder by seed, each with its solution file (None if absent)."""
    out = {}
    for path in sorted(folder.glob("guess_*.json")) if folder.is_dir() else []:
        record = _read_json(path, notes)
        if not isinstance(record, dict):
            if record is not None:
                notes.append(f"{path}: not a solve record, skipped")
            continue
        try:
            seed = int(record.get("seed", path.stem.split("_")[1]))
        except (ValueError, IndexError):
            notes.append(f"{path}: no seed, skipped")
            continue
        npz = path.with_suffix(".npz")
        out[seed] = (record, npz if npz.is_file() else None)
    return out


def _number(value) -> float | None:
    """``value`` as a finite float, else None."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def _optimum(run: ConditionRun, record: dict, solution: Path | None, folder: str) -> Optimum:
    """The table row of one valid record (cost parts, gait readout), tolerating missing keys."""
    cost = (record.get("validity") or {}).get("cost") or {}
    total = _number(record.get("cost_of_transport"))
    total = _number(cost.get("total")) if total is None else total
    work, rate = _number(cost.get("work")), _number(cost.get("force_rate"))
    share = _number(cost.get("force_rate_share"))
    if share is None and rate is not None and total:
        share = rate / total
    gait = record.get("gait") or {}
    duty = gait.get("duty_factor") or {}
    humps = gait.get("grf_humps") or {}
    stiffness = gait.get("stiffness") or {}
    hl, pl, fl = (_number(gait.get(k)) for k in ("hind_lag", "pair_lag", "fore_lag"))
    swapped = gait.get("forelimbs_swapped")
    raw_pl = raw_fl = None
    if pl is not None and fl is not None and swapped is not None:
        # The transformation swapped LF and RF: PL = RF - LH, FL = LF - RF (quadgym.gait).
        raw_pl, raw_fl = ((pl + fl) % 1.0, (-fl) % 1.0) if swapped else (pl, fl)
    return Optimum(
        condition=run.key,
        preset=run.preset,
        speed=run.speed,
        stride_length=run.stride_length,
        c1d=run.c1d,
        seed=int(record["seed"]),
        folder=folder,
        mesh_intervals=(record.get("nlp") or {}).get("intervals"),
        cost=total,
        work=work,
        force_rate=rate,
        force_rate_share=share,
        gait=gait.get("gait"),
        mechanics=gait.get("mechanics"),
        hind_lag=hl,
        pair_lag=pl,
        fore_lag=fl,
        raw_pair_lag=raw_pl,
        raw_fore_lag=raw_fl,
        forelimbs_swapped=swapped,
        duty_lh=_number(duty.get("LH")),
        duty_rh=_number(duty.get("RH")),
        duty_lf=_number(duty.get("LF")),
        duty_rf=_number(duty.get("RF")),
        humps_fore=humps.get("fore"),
        humps_hind=humps.get("hind"),
        stiffness_fore=_number(stiffness.get("fore")),
        stiffness_hind=_number(stiffness.get("hind")),
        threshold=_number(gait.get("threshold")),
        solution=None if solution is None else str(solution),
    )


def _condition_optima(run: ConditionRun, notes: list[str]) -> tuple[ConditionRun, list[Optimum]]:
    """Read one condition folder: its counts and its valid optima, relative costs filled in."""
    coarse = _records(run.folder / "solves", notes)
    refined = _records(run.folder / "refined", notes)
    rows = []
    for seed in sorted(set(coarse) | set(refined)):
        for folder, records in (("refined", refined), ("solves", coarse)):
            record, solution = records.get(seed, ({}, None))
            if record.get("valid"):
                record = {"seed": seed, **record}
                rows.append(_optimum(run, record, solution, folder))
                break
    unranked = [o for o in rows if o.cost is None]
    if unranked:
        notes.append(f"{run.key}: {len(unranked)} valid record(s) without J_tot, left out")
    rows = [o for o in rows if o.cost is not None]
    lacking = sum(o.gait is None for o in rows)
    if lacking:
        notes.append(f"{run.key}: {lacking} valid record(s) without a gait readout")
    if rows and not (run.folder / "refined").is_dir():
        notes.append(f"{run.key}: no refined/ folder; optima are the multistart's own solves")
    polished = [o for o in rows if o.folder == "refined"]
    best = min(polished or rows, key=lambda o: o.cost) if rows else None
    rows = [
        replace(
            o,
            relative_cost=o.cost / best.cost if best.cost else math.nan,
            cost_above_best=o.cost - best.cost,
            best=o is best,
        )
        for o in rows
    ]
    counts = replace(
        run,
        guesses=len(coarse),
        valid=sum(bool(r.get("valid")) for r, _ in coarse.values()),
        refined=len(refined),
    )
    return counts, rows


def _single_run(root: Path, key: str, notes: list[str]) -> ConditionRun:
    """A condition from one store folder's run.json (or, lacking it, a solution's metadata)."""
    run = _read_json(root / "run.json", notes)
    if run is None:
        npz = next(iter(sorted((root / "solves").glob("guess_*.npz"))), None)
        run = _solution_metadata(npz, notes) if npz else None
        notes.append(
            f"{key}: no run.json; "
            + (f"problem read from {npz.name}" if run else "its problem is unknown")
        )
    run = run or {}
    morphology = run.get("morphology") or {}
    return ConditionRun(key, root, _preset_of(morphology), morphology, run.get("condition") or {})


def _solution_metadata(path: Path, notes: list[str]) -> dict | None:
    try:
        with np.load(path) as data:
            return json.loads(str(data["metadata"]))
    except (OSError, KeyError, ValueError) as err:
        notes.append(f"{path}: unreadable metadata ({err})")
        return None


def load_store(path) -> StoreTable:
    """Read a sweep (``sweep.json``) or a single ``quadgym solve`` folder into a table.

    Raises:
        ValueError: naming ``path`` if it is not a folder, or neither a sweep nor a run store.
    """
    root = Path(path)
    if not root.is_dir():
        raise ValueError(f"store {str(root)!r} is not a folder")
    notes: list[str] = []
    sweep = root / "sweep.json"
    if sweep.is_file():
        entries = (_read_json(sweep, notes) or {}).get("conditions")
        if not isinstance(entries, list):
            raise ValueError(f"store {str(root)!r}: {sweep.name} has no list of conditions")
        bad = [e for e in entries if not (isinstance(e, dict) and "key" in e)]
        if bad:
            notes.append(f"{sweep}: {len(bad)} condition(s) without a key, skipped")
        kind = "sweep"
        runs = [_sweep_condition(root, e, notes) for e in entries if e not in bad]
    elif (root / "run.json").is_file() or (root / "solves").is_dir():
        kind, runs = "single run", [_single_run(root, root.resolve().name, notes)]
    else:
        raise ValueError(
            f"store {str(root)!r} is neither a sweep (no sweep.json) nor a quadgym solve "
            f"folder (no run.json or solves/)"
        )
    conditions, optima = [], []
    for run in runs:
        counts, rows = _condition_optima(run, notes)
        conditions.append(counts)
        optima += rows
    return StoreTable(root, kind, tuple(conditions), tuple(optima), tuple(notes))


def _sweep_condition(root: Path, entry: dict, notes: list[str]) -> ConditionRun:
    """A sweep.json entry (key, morphology, condition), its folder's run.json filling any
    field the entry lacks. The preset is the Table 2 case whose morphology it has: a sweep's
    ``preset`` names the base of a custom morphology too."""
    key = str(entry["key"])
    folder = root / "conditions" / key
    if not folder.is_dir():
        notes.append(f"{key}: no folder {folder}, not run yet")
    stored = _single_run(folder, key, []) if folder.is_dir() else ConditionRun(key, folder, None)
    morphology = entry.get("morphology") or stored.morphology
    return ConditionRun(
        key,
        folder,
        _preset_of(morphology),
        morphology,
        entry.get("condition") or stored.condition,
    )


# -- the paper's cases -------------------------------------------------------------------------
def paper_dalmatian(runs: list[ConditionRun]) -> bool:
    """Whether ``runs`` are the paper's Fig 3-4 case: the Dalmatian at U'_H = 0.39, D' = 1.21."""
    case = PRESETS["dalmatian"]
    return all(
        c.preset == "dalmatian"
        and _close(c.speed, case.speed)
        and _close(c.stride_length, case.stride(case.speed))
        for c in runs
    )


def paper_malinois(runs: list[ConditionRun]) -> bool:
    """Whether ``runs`` are the paper's Fig 8-10 case: the Malinois, D' = 1.04 + 1.36 U'_H,
    c'_1D = 3e-3."""
    case = PRESETS["malinois"]
    return all(
        c.preset == "malinois"
        and c.speed is not None
        and _close(c.stride_length, case.stride(c.speed))
        and _close(c.c1d, DALMATIAN_FORCE_RATE_COEFFICIENT)
        for c in runs
    )
