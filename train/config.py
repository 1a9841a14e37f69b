"""Training configuration: PPO hyperparameters keyed by env id, in the RL Zoo's format.

``train/hyperparams/ppo.yml`` is an rl_zoo3 hyperparameter file: ``python -m rl_zoo3.train
--algo ppo --env ID --gym-packages quadgym -conf train/hyperparams/ppo.yml`` trains from it, and
:func:`load_config` reads the same entries for ``quadgym train``. An entry holds the zoo's keys:

- ``n_timesteps``: env steps to train for, summed over the envs;
- ``policy``: ``MlpPolicy``, the only policy ``quadgym train`` builds;
- ``n_envs``: training envs (1 if absent, as in the zoo);
- ``normalize``: the arguments of ``VecNormalize``: ``true`` (its defaults), or the zoo's string
  of a dict, e.g. ``"{'norm_obs': True, 'norm_reward': True}"``; the entry's ``gamma``, if
  given, is its discount too, as the zoo sets it. ``quadgym train`` always normalises, so the
  key is required;
- ``env_kwargs``: keyword arguments for ``gymnasium.make``;
- ``policy_kwargs``: the zoo's string ``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"``;
- every other key: an argument of ``stable_baselines3.PPO``.

Nothing is evaluated: :func:`parse_zoo_dict` parses the strings with :mod:`ast` and accepts
literals, ``dict(...)`` of keyword arguments, ``{...}`` and ``nn.<name>`` for the activations
in :data:`ACTIVATIONS`. The zoo's keys that ``quadgym train`` does not implement (frame
stacking, wrappers, callbacks, monitor arguments) and the zoo's schedule strings are refused.

What only ``quadgym train`` uses lives under the top-level key :data:`QUADGYM_SECTION`, which
is no env id, so the zoo never reads it: per env id ``eval_freq``, ``n_eval_episodes`` and
``checkpoint_freq`` (:class:`TrainConfig`'s defaults where absent). The zoo takes its own
from flags (``--eval-freq``, ``--eval-episodes``, ``--save-freq``); unknown keys in an entry
would reach PPO and crash it. A run writes its resolved configuration (:class:`TrainConfig` as
YAML, with the seed and the git revision) into its folder, and ``--resume`` refuses a
different one.
"""

from __future__ import annotations

import ast
import copy
import subprocess
from dataclasses import asdict, dataclass, field
from pathlib import Path

import yaml

__all__ = [
    "ACTIVATIONS",
    "DEFAULT_HYPERPARAMS",
    "POLICY_FILES",
    "QUADGYM_SECTION",
    "TrainConfig",
    "check_policy_folder",
    "git_revision",
    "load_config",
    "parse_zoo_dict",
]

#: The YAML file shipped with the package.
DEFAULT_HYPERPARAMS = Path(__file__).parent / "hyperparams" / "ppo.yml"
#: Activations the hyperparameters may name (``nn.<name>``), torch.nn class names.
ACTIVATIONS = ("Tanh", "ReLU", "ELU", "LeakyReLU")
#: The top-level key of the settings only ``quadgym train`` reads, per env id.
QUADGYM_SECTION = "quadgym_train"
#: The settings under :data:`QUADGYM_SECTION`.
_QUADGYM_KEYS = ("eval_freq", "n_eval_episodes", "checkpoint_freq")
#: Keys of the zoo that ``quadgym train`` does not implement.
_UNSUPPORTED = ("frame_stack", "env_wrapper", "vec_env_wrapper", "callback", "monitor_kwargs")
#: PPO arguments that the zoo turns from strings (``lin_0.0003``) into schedules.
_SCHEDULES = ("learning_rate", "clip_range", "clip_range_vf")


@dataclass(frozen=True)
class TrainConfig:
    """One PPO run.

    Attributes (in parentheses the hyperparameter file's key, see the module docstring):
        env_id: a registered quadgym id, e.g. ``quadgym/Quadruped-Labrador-v0``.
        seed: seeds PPO, the training envs (seed, seed + 1, ...) and evaluation (seed + 1000).
        total_timesteps: env steps to train for, summed over the ``n_envs`` envs
            (``n_timesteps``).
        n_envs: training envs stepped in one process (DummyVecEnv; ``n_envs``).
        env_kwargs: keyword arguments for ``gymnasium.make`` (``env_kwargs``).
        ppo: keyword arguments for ``stable_baselines3.PPO``, the activation by name (PPO's
            keys and ``policy_kwargs``).
        normalize: keyword arguments for ``VecNormalize`` (``normalize`` and ``gamma``).
        eval_freq: evaluate every this many env steps (summed over envs).
        n_eval_episodes: episodes per evaluation.
        checkpoint_freq: save model and normalisation every this many env steps.
    """

    env_id: str
    seed: int = 0
    total_timesteps: int = 1_000_000
    n_envs: int = 4
    env_kwargs: dict = field(default_factory=dict)
    ppo: dict = field(default_factory=dict)
    normalize: dict = field(default_factory=dict)
    eval_freq: int = 20_000
    n_eval_episodes: int = 2
    checkpoint_freq: int = 50_000

    def __post_init__(self):
        for name in ("total_timesteps", "n_envs", "eval_freq", "n_eval_episodes"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        if not (isinstance(self.seed, int) and self.seed >= 0):
            raise ValueError(f"seed must be an integer >= 0, got {self.seed!r}")
        activation = self.ppo.get("policy_kwargs", {}).get("activation_fn", "Tanh")
        if activation not in ACTIVATIONS:
            raise ValueError(
                f"ppo.policy_kwargs.activation_fn must be one of {ACTIVATIONS}, got {activation!r}"
            )

    def ppo_kwargs(self) -> dict:
        """``ppo`` with the activation name resolved to its torch class."""
        import torch

        kwargs = copy.deepcopy(self.ppo)
        policy = kwargs.setdefault("policy_kwargs", {})
        policy["activation_fn"] = getattr(torch.nn, policy.get("activation_fn", "Tanh"))
        return kwargs

    def as_dict(self) -> dict:
        return asdict(self)

    def write(self, path: Path, **extra) -> None:
        """Write the resolved configuration (plus ``extra``, e.g. the revision) as YAML."""
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(yaml.safe_dump({**self.as_dict(), **extra}, sort_keys=False))

    @classmethod
    def read(cls, path: Path) -> TrainConfig:
        """Read a configuration written by :meth:`write` (extra keys are ignored); an env id
        of :data:`quadgym.envs.RENAMED_IDS` is read as the id of its task, with a notice."""
        from quadgym.envs import current_env_id

        data = yaml.safe_load(Path(path).read_text())
        names = cls.__dataclass_fields__
        config = {k: v for k, v in data.items() if k in names}
        if "env_id" in config:
            config["env_id"] = current_env_id(config["env_id"], str(path))
        return cls(**config)


def load_config(
    env_id: str,
    hyperparams: Path = DEFAULT_HYPERPARAMS,
    **overrides,
) -> TrainConfig:
    """The configuration of ``env_id`` from the zoo-format file ``hyperparams``, with its
    :data:`QUADGYM_SECTION` settings and ``overrides`` (TrainConfig fields) applied.

    Raises:
        ValueError: if the file is missing or no YAML mapping, has no entry for ``env_id`` (the
            message lists those it has), or the entry is not one ``quadgym train`` can run (the
            message names the key).
    """
    if not Path(hyperparams).is_file():
        raise ValueError(f"hyperparameter file {hyperparams} does not exist")
    table = yaml.safe_load(Path(hyperparams).read_text())
    if not isinstance(table, dict):
        raise ValueError(f"hyperparameter file {hyperparams} is no YAML mapping of env ids")
    if env_id == QUADGYM_SECTION or env_id not in table:
        known = sorted(k for k in table if k != QUADGYM_SECTION)
        raise ValueError(f"no hyperparameters for env id {env_id!r} in {hyperparams}: {known}")
    only_quadgym = (table.get(QUADGYM_SECTION) or {}).get(env_id) or {}
    unknown = sorted(set(only_quadgym) - set(_QUADGYM_KEYS))
    if unknown:
        raise ValueError(
            f"{QUADGYM_SECTION}.{env_id}: unknown keys {unknown}, known {_QUADGYM_KEYS}"
        )
    entry = {**_from_zoo(env_id, table[env_id]), **only_quadgym}
    entry.update({k: v for k, v in overrides.items() if v is not None})
    return TrainConfig(env_id=env_id, **entry)


def _from_zoo(env_id: str, zoo_entry: dict) -> dict:
    """TrainConfig's fields from the zoo entry of ``env_id`` (which stays unchanged)."""
    entry = copy.deepcopy(zoo_entry)
    missing = [k for k in ("n_timesteps", "policy", "normalize") if k not in entry]
    if missing:
        raise ValueError(f"{env_id}: the entry needs {missing}")
    unsupported = [k for k in _UNSUPPORTED if k in entry]
    if unsupported:
        raise ValueError(f"{env_id}: quadgym train does not implement {unsupported}")
    schedules = [k for k in _SCHEDULES if isinstance(entry.get(k), str)]
    if schedules:
        raise ValueError(f"{env_id}: quadgym train takes numbers, not schedules, for {schedules}")
    policy = entry.pop("policy")
    if policy != "MlpPolicy":
        raise ValueError(f"{env_id}: policy must be 'MlpPolicy', got {policy!r}")
    steps = entry.pop("n_timesteps")
    if isinstance(steps, float) and steps.is_integer():  # the zoo writes 1e6 as a float
        steps = int(steps)
    normalize = entry.pop("normalize")
    if normalize is True:
        normalize = {}
    elif isinstance(normalize, str):
        normalize = parse_zoo_dict(normalize)
    elif not isinstance(normalize, dict):
        raise ValueError(
            f"{env_id}: normalize must be true or a dict (quadgym train always normalises), "
            f"got {normalize!r}"
        )
    if "gamma" in entry:
        normalize["gamma"] = entry["gamma"]
    if isinstance(entry.get("policy_kwargs"), str):
        entry["policy_kwargs"] = parse_zoo_dict(entry["policy_kwargs"])
    return {
        "total_timesteps": steps,
        "n_envs": entry.pop("n_envs", 1),
        "env_kwargs": entry.pop("env_kwargs", {}),
        "ppo": entry,
        "normalize": normalize,
    }


def parse_zoo_dict(text: str) -> dict:
    """The dict that the zoo would evaluate the string ``text`` to, parsed instead: a
    ``dict(key=value, ...)`` or ``{"key": value, ...}`` of literals, lists and such dicts, with
    ``nn.<name>`` (a name in :data:`ACTIVATIONS`) read as the name, e.g.
    ``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"`` -> ``{"net_arch": [64, 64],
    "activation_fn": "Tanh"}``. Anything else raises ``ValueError``."""
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError:
        raise ValueError(f"not a Python expression: {text!r}") from None
    value = _parsed(tree.body, text)
    if not isinstance(value, dict):
        raise ValueError(f"not a dict: {text!r}")
    return value


def _parsed(node: ast.expr, text: str):
    """The value of one node of :func:`parse_zoo_dict`'s expression ``text``."""
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict":
        if not node.args and all(k.arg is not None for k in node.keywords):
            return {k.arg: _parsed(k.value, text) for k in node.keywords}
    elif isinstance(node, ast.Dict) and all(
        isinstance(k, ast.Constant) and isinstance(k.value, str) for k in node.keys
    ):
        pairs = zip(node.keys, node.values, strict=True)
        return {k.value: _parsed(v, text) for k, v in pairs}
    elif isinstance(node, ast.List):
        return [_parsed(item, text) for item in node.elts]
    elif isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
        if node.value.id == "nn" and node.attr in ACTIVATIONS:
            return node.attr
    elif isinstance(node, (ast.Constant, ast.UnaryOp)):
        return ast.literal_eval(node)
    raise ValueError(
        f"{ast.unparse(node)!r} in {text!r} is none of: a literal, a list, dict(...), {{...}}, "
        f"nn.<activation> with the activation one of {ACTIVATIONS}"
    )


def git_revision(path: Path = Path(__file__).parent) -> str:
    """The git revision of the checkout holding ``path`` (``+dirty`` if modified), or unknown."""
    try:
        rev = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=path, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=path,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return rev + ("+dirty" if dirty else "")


#: The files of a policy folder, as ``quadgym train`` and ``quadgym clone`` write it.
POLICY_FILES = ("policy.zip", "vecnormalize.pkl", "config.yml")


def check_policy_folder(folder: Path) -> None:
    """Raise ``ValueError`` naming what ``folder`` lacks of :data:`POLICY_FILES`."""
    missing = [name for name in POLICY_FILES if not (Path(folder) / name).is_file()]
    if missing:
        raise ValueError(f"{folder} is no policy folder: it lacks {', '.join(missing)}")
