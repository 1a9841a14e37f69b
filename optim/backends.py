"""Where a batch of solves runs: worker processes on this machine, or the workers of Ray.

A backend calls ``function(task)`` for every task and hands each result to ``on_result`` in
this process as it completes (completion order). The functions run this way
(:func:`quadgym.optim.job.run_job`, :func:`quadgym.optim.polish.run_polish`) write their results to
the results store themselves, so a finished solve survives the process that asked for it.

- ``local`` (default): :func:`quadgym.optim.multistart.pool_map`, ``jobs`` worker processes
  (forked on Linux after the parent built the NLPs) that die with their parent.
- ``ray``: one Ray task per solve (1 CPU each), results taken as they complete
  (``ray.wait``). With ``address`` it connects to a running cluster (``ray start --head`` on
  the head node, ``ray start --address=HEAD:6379`` on the others) and uses all of its CPUs;
  without, it starts a local Ray instance with ``jobs`` CPUs for the run and stops it after.
  A connection made before (``ray.init`` by the caller) is used as it is and left open.
  Every worker runs with one BLAS thread (``OMP_NUM_THREADS=1``, ``OPENBLAS_NUM_THREADS=1``),
  as the local workers do. On a cluster the workers write to the store path they are given,
  so the results folder must be on a filesystem shared by every node (same absolute path),
  and quadgym must be installed on every node. If the driver dies, Ray kills the workers of
  its job: a solve in flight is lost unstored and solved again on restart, a stored one never.

Ray is an optional dependency: ``pip install "quadgym[cluster]"``.
"""

from __future__ import annotations

import contextlib
import importlib.util
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TypeVar

from quadgym.optim.multistart import mapped_by, pool_map

__all__ = ["BACKENDS", "Backend", "Mapper"]

T = TypeVar("T")

#: A function that runs ``function`` on every task: ``map(function, tasks, on_result)``.
Mapper = Callable[[Callable[[T], dict], list[T], Callable[[dict], None] | None], None]

BACKENDS = ("local", "ray")

#: Environment of every Ray worker: one BLAS thread (the workers already fill the CPUs).
RAY_RUNTIME_ENV = {"env_vars": {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}}

_NO_RAY = 'the ray backend needs Ray, which is not installed: pip install "quadgym[cluster]"'


@dataclass(frozen=True)
class Backend:
    """Where solves run.

    Attributes:
        name: ``"local"`` (worker processes on this machine) or ``"ray"``.
        jobs: local worker processes, or the CPUs of the local Ray instance started for the
            run; >= 1. Unused when connecting to a Ray cluster (it uses all its CPUs).
        address: Ray cluster to connect to (``"HOST:6379"``, or ``"auto"`` for the one this
            node belongs to); ``None`` starts a local instance. Only with ``name="ray"``.
    """

    name: str = "local"
    jobs: int = 1
    address: str | None = None

    def __post_init__(self):
        if self.name not in BACKENDS:
            raise ValueError(f"backend must be one of {list(BACKENDS)}, got {self.name!r}")
        if not (isinstance(self.jobs, int) and self.jobs >= 1):
            raise ValueError(f"jobs must be an integer >= 1, got {self.jobs!r}")
        if self.address is not None and self.name != "ray":
            raise ValueError(f"an address needs the ray backend, got backend {self.name!r}")
        if self.address is not None and not (isinstance(self.address, str) and self.address):
            raise ValueError(f"address must be a non-empty 'HOST:PORT', got {self.address!r}")
        if self.name == "ray" and importlib.util.find_spec("ray") is None:
            raise ValueError(_NO_RAY)

    @contextlib.contextmanager
    def open(self) -> Iterator[Mapper]:
        """Start (or connect to) the backend; yield its ``map(function, tasks, on_result)``."""
        if self.name == "local":
            yield lambda function, tasks, on_result=None: pool_map(
                function, tasks, self.jobs, on_result
            )
            return
        with _ray_session(self.jobs, self.address) as ray:
            remote = ray.remote(_call).options(num_cpus=1, runtime_env=RAY_RUNTIME_ENV)
            yield lambda function, tasks, on_result=None: _ray_map(
                ray, remote, function, tasks, on_result
            )

    @contextlib.contextmanager
    def session(self) -> Iterator[None]:
        """Run every :func:`~quadgym.optim.multistart.pool_map` inside this context on this
        backend: for commands that solve in many batches (``quadgym compare --speeds``,
        ``quadgym loop``). The local backend leaves each batch to its own worker processes."""
        if self.name == "local":
            yield
            return
        with self.open() as run, mapped_by(run):
            yield


def _call(function: Callable[[T], dict], task: T) -> dict:
    """The Ray task: ``function(task)`` in a Ray worker."""
    return function(task)


@contextlib.contextmanager
def _ray_session(jobs: int, address: str | None):
    """Ray, connected to ``address`` or to a local instance of ``jobs`` CPUs started here."""
    try:
        import ray
    except ImportError:
        raise ImportError(_NO_RAY) from None
    if ray.is_initialized():  # the caller's connection: use it, leave it open
        yield ray
        return
    if address is None:
        ray.init(num_cpus=jobs, include_dashboard=False)
    else:
        ray.init(address=address)
    try:
        yield ray
    finally:
        ray.shutdown()


def _ray_map(ray, remote, function, tasks: list, on_result) -> None:
    """Submit every task, hand each result to ``on_result`` as it completes."""
    handle = on_result or (lambda result: None)
    pending = [remote.remote(function, task) for task in tasks]
    try:
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                handle(ray.get(ref))
    finally:
        for ref in pending:  # after an error: no orphan goes on solving
            ray.cancel(ref, force=True)
