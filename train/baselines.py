"""Baselines of trained agents, as the RL Zoo reports them, with the optimality gap.

An agent is either a ``quadgym train`` policy folder (policy.zip, vecnormalize.pkl,
config.yml; PPO) or an RL Zoo run folder, as ``python -m rl_zoo3.train --algo ALGO --env ID
-f LOGS`` writes it: ``LOGS/ALGO/<name>_<n>/`` with the model ``<name>.zip``, the monitor files
``*.monitor.csv`` (the wall time of training is their last ``t``) and a folder ``<name>/``
holding ``args.yml`` (algorithm, env id, seed), ``config.yml`` (the hyperparameters: env
kwargs, normalisation, steps) and, if the run normalised, ``vecnormalize.pkl``.

Each agent runs ``episodes`` mean-action episodes from reset seeds 0 .. episodes - 1
(:func:`quadgym.train.evaluate.rollout`). An episode **holds the speed** if it completes every
stride of the episode without falling and each stride after the first (which starts from the
reset state) covers D' within ``tolerance``. The optimality gap is the episode's cost of
transport (mean J_tot, Eq 19, over the strides after the first) over the optimiser's J_tot at
the same condition: the ``optimum`` given, else the optimum the env replays
(``quadgym/QuadrupedTracking-<Preset>-v0``'s reference stride).
"""

from __future__ import annotations

import csv
import importlib
import math
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np
import yaml

from quadgym.envs import current_env_id
from quadgym.tables import write_table
from quadgym.train.config import POLICY_FILES, TrainConfig, parse_zoo_dict
from quadgym.train.evaluate import rollout

__all__ = [
    "ALGORITHMS",
    "Agent",
    "baseline_table",
    "evaluate_agent",
    "find_agents",
    "write_baselines",
]

#: The algorithms an agent may be trained with: name -> "module:class".
ALGORITHMS = {
    "a2c": "stable_baselines3:A2C",
    "ddpg": "stable_baselines3:DDPG",
    "ppo": "stable_baselines3:PPO",
    "sac": "stable_baselines3:SAC",
    "td3": "stable_baselines3:TD3",
    "tqc": "sb3_contrib:TQC",
}


class _ZooLoader(yaml.SafeLoader):
    """A safe YAML loader that reads the zoo's ``OrderedDict`` tags as plain dicts."""


_ZooLoader.add_constructor(
    "tag:yaml.org,2002:python/object/apply:collections.OrderedDict",
    lambda loader, node: dict(loader.construct_sequence(node.value[0], deep=True)),
)


def _read_zoo_yaml(path: Path) -> dict:
    return yaml.load(path.read_text(), Loader=_ZooLoader)


@dataclass(frozen=True)
class Agent:
    """A trained agent and what its training recorded.

    Attributes:
        folder: the policy folder or zoo run folder.
        algo: algorithm name, a key of :data:`ALGORITHMS`.
        env_id: the env it was trained on; env_kwargs: the env's keyword arguments.
        seed: training seed; timesteps: env steps trained.
        wall_seconds: training wall time [s]; NaN where the folder does not record it.
        model: path of the model (.zip); normalize: path of the ``VecNormalize`` statistics,
            or None if the agent was trained without.
    """

    folder: Path
    algo: str
    env_id: str
    env_kwargs: dict
    seed: int
    timesteps: int
    wall_seconds: float
    model: Path
    normalize: Path | None

    @classmethod
    def read(cls, folder: str | Path) -> Agent:
        """The agent of a policy folder or zoo run folder (module docstring). An env id of
        :data:`quadgym.envs.RENAMED_IDS` is read as the id of its task, with a notice.

        Raises:
            ValueError: if ``folder`` is neither, naming what it lacks.
        """
        folder = Path(folder)
        if all((folder / name).is_file() for name in POLICY_FILES):
            config = TrainConfig.read(folder / "config.yml")
            return cls(
                folder,
                "ppo",
                config.env_id,
                dict(config.env_kwargs),
                config.seed,
                config.total_timesteps,
                math.nan,
                folder / "policy.zip",
                folder / "vecnormalize.pkl",
            )
        stats = [p.parent for p in folder.glob("*/args.yml")]
        if len(stats) != 1 or not (folder / f"{stats[0].name}.zip").is_file():
            raise ValueError(
                f"{folder} is neither a policy folder ({', '.join(POLICY_FILES)}) nor an RL "
                "Zoo run folder (<name>.zip beside <name>/args.yml)"
            )
        stats = stats[0]
        args = _read_zoo_yaml(stats / "args.yml")
        hyper = _read_zoo_yaml(stats / "config.yml")
        if args["algo"] not in ALGORITHMS:
            raise ValueError(f"{folder}: algorithm {args['algo']!r} not in {sorted(ALGORITHMS)}")
        kwargs = hyper.get("env_kwargs") or {}
        normalize = stats / "vecnormalize.pkl"
        return cls(
            folder,
            args["algo"],
            current_env_id(args["env"], str(stats / "args.yml")),
            parse_zoo_dict(kwargs) if isinstance(kwargs, str) else dict(kwargs),
            int(args["seed"]),
            _trained_steps(args, hyper),
            _monitor_seconds(folder),
            folder / f"{stats.name}.zip",
            normalize if normalize.is_file() else None,
        )

    def load(self):
        """(model, normalize): the model on the CPU and its observation statistics
        (``training`` off), or None for ``normalize``."""
        from quadgym.train.ppo import load_statistics

        module, name = ALGORITHMS[self.algo].split(":")
        try:
            algorithm = getattr(importlib.import_module(module), name)
        except ImportError as e:
            raise ValueError(f"{self.folder}: {self.algo} needs the package {module}") from e
        model = algorithm.load(self.model, device="cpu")
        if self.normalize is None:
            return model, None
        return model, load_statistics(self.normalize, self.env_id, self.env_kwargs)


def _trained_steps(args: dict, hyper: dict) -> int:
    """The zoo run's env steps: its ``-n`` if given (> 0), else the hyperparameters'."""
    given = int(args.get("n_timesteps") or -1)
    return given if given > 0 else int(float(hyper["n_timesteps"]))


def _monitor_seconds(folder: Path) -> float:
    """The largest ``t`` of the folder's monitor files: the training wall time [s]."""
    ends = []
    for path in folder.glob("*.monitor.csv"):
        with path.open() as fh:
            rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
        ends += [float(rows[-1]["t"])] if rows else []
    return max(ends, default=math.nan)


def find_agents(paths) -> list[Agent]:
    """The agents of ``paths``: each an agent folder, or a folder searched for them (an RL
    Zoo log folder: ``ALGO/<name>_<n>/``), in sorted order.

    Raises:
        ValueError: if a path holds no agent.
    """
    agents = []
    for path in map(Path, paths):
        try:
            agents.append(Agent.read(path))
            continue
        except ValueError:
            pass
        found = sorted({p.parent.parent for p in path.glob("**/*/args.yml")})
        found += sorted({p.parent for p in path.glob("**/policy.zip")})
        if not found:
            raise ValueError(f"{path} holds no policy folder and no RL Zoo run")
        agents += [Agent.read(f) for f in found]
    return agents


def evaluate_agent(
    agent: Agent, episodes: int = 10, tolerance: float = 0.05, optimum: float | None = None
) -> list[dict]:
    """One row per mean-action episode of ``agent`` (reset seeds 0 .. episodes - 1).

    Args:
        agent: the agent.
        episodes: episodes to run, >= 1.
        tolerance: the largest |stride distance / D' - 1| of a stride that holds the speed.
        optimum: the optimiser's J_tot at the env's condition; default: that of the reference
            stride the env replays, NaN (no gap) for an env that replays none.

    Returns:
        Rows of the agent's env_id, algo, seed, timesteps, wall_seconds, the episode's reset
        seed (episode), episode_return, strides, fell, holds_speed, speed_ratio, speed_error,
        cost_of_transport, optimum, gap and the last stride's gait columns.

    Raises:
        ValueError: if ``episodes`` < 1, ``tolerance`` is not in (0, 1), or the agent's env is
            no quadgym env (it does not say the stride periods one step lasts).
    """
    if not (isinstance(episodes, int) and episodes >= 1):
        raise ValueError(f"episodes must be an integer >= 1, got {episodes!r}")
    if not 0.0 < tolerance < 1.0:
        raise ValueError(f"tolerance must lie in (0, 1), got {tolerance}")
    env = gym.make(agent.env_id, **agent.env_kwargs)
    if not hasattr(env.unwrapped, "dt_normalised"):
        env.close()
        raise ValueError(
            f"{agent.folder}: {agent.env_id} is no quadgym env (it has no dt_normalised, the "
            "stride periods one step lasts)"
        )
    model, normalize = agent.load()
    if optimum is None:
        reference = getattr(env.unwrapped, "reference", None)
        optimum = reference.cost_of_transport if reference is not None else math.nan
    # strides of a full episode (dt_normalised: the strides one step lasts, in every family)
    full = round(env.spec.max_episode_steps * env.unwrapped.dt_normalised)
    rows = []
    for seed in range(episodes):
        r, _ = rollout(model, env, seed, normalize=normalize)
        rows.append(
            {
                "env_id": agent.env_id,
                "algo": agent.algo,
                "seed": agent.seed,
                "timesteps": agent.timesteps,
                "wall_seconds": agent.wall_seconds,
                "episode": seed,
                "episode_return": r.episode_return,
                "strides": r.strides,
                "fell": r.terminated,
                "holds_speed": bool(
                    not r.terminated and r.strides >= full and r.speed_error <= tolerance
                ),
                "speed_ratio": r.speed_ratio,
                "speed_error": r.speed_error,
                "cost_of_transport": r.cost_of_transport,
                "optimum": optimum,
                "gap": r.cost_of_transport / optimum,
                **r.gait_columns(),
            }
        )
    env.close()
    return rows


def _span(values, digits: int) -> str:
    """``a`` or ``a-b``: the range of ``values`` at ``digits`` decimals ('-' if all NaN)."""
    values = [v for v in values if not math.isnan(v)]
    if not values:
        return "-"
    low, high = f"{min(values):.{digits}f}", f"{max(values):.{digits}f}"
    return low if low == high else f"{low}-{high}"


def baseline_table(rows: list[dict]) -> list[dict]:
    """One row per env id and algorithm from :func:`evaluate_agent`'s episode rows.

    Columns: env_id, algo, seeds (trained), seeds_holding (seeds whose every episode holds
    the speed), episode_return (mean +- std over each seed's episodes, per seed), timesteps,
    wall_minutes, strides (mean over all episodes), and over the episodes that held the speed:
    speed_ratio, cost_of_transport, gap (ranges of the per-seed means) and gaits (the last
    strides' classes, by count).
    """
    table = []
    for key in sorted({(r["env_id"], r["algo"]) for r in rows}):
        group = [r for r in rows if (r["env_id"], r["algo"]) == key]
        seeds = sorted({r["seed"] for r in group})
        per_seed = {s: [r for r in group if r["seed"] == s] for s in seeds}
        held = {s: [r for r in rs if r["holds_speed"]] for s, rs in per_seed.items()}
        gaits: dict[str, int] = {}
        for r in (r for rs in held.values() for r in rs):
            gaits[r["gait"]] = gaits.get(r["gait"], 0) + 1

        def means(name, held=held):
            return [float(np.mean([r[name] for r in rs])) for rs in held.values() if rs]

        table.append(
            {
                "env_id": key[0],
                "algo": key[1],
                "seeds": len(seeds),
                "seeds_holding": sum(all(r["holds_speed"] for r in rs) for rs in per_seed.values()),
                "episode_return": ", ".join(
                    f"{np.mean([r['episode_return'] for r in rs]):.1f} +- "
                    f"{np.std([r['episode_return'] for r in rs]):.1f}"
                    for rs in per_seed.values()
                ),
                "timesteps": _span([float(r["timesteps"]) for r in group], 0),
                "wall_minutes": _span([r["wall_seconds"] / 60 for r in group], 1),
                "strides": float(np.mean([r["strides"] for r in group])),
                "speed_ratio": _span(means("speed_ratio"), 3),
                "cost_of_transport": _span(means("cost_of_transport"), 3),
                "gap": _span(means("gap"), 2),
                "gaits": ", ".join(f"{g} {n}" for g, n in sorted(gaits.items())) or "-",
            }
        )
    return table


def write_baselines(rows: list[dict], out: str | Path) -> list[dict]:
    """Write ``episodes.csv`` / ``.md`` (``rows``) and ``baselines.csv`` / ``.md``
    (:func:`baseline_table`) into ``out``; returns the table."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    table = baseline_table(rows)
    write_table(out, "episodes", rows)
    write_table(out, "baselines", table)
    return table
