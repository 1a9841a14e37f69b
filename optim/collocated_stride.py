"""A collocated stride on its mesh: the mesh's times and the interpolation of its polynomials."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from quadgym.optim.collocation import RadauScheme

__all__ = ["CollocatedStride"]


@dataclass
class CollocatedStride:
    """States and controls on a Radau mesh of one stride.

    Attributes:
        widths: (N,) mesh interval widths, fractions of the stride, summing to 1.
        degree: collocation points per interval, d.
        states: (16, N d + 1) states at interval starts and Radau points.
        controls: (n_u, N d) controls at the Radau points.
        footfalls: (4,) trailing footfall positions f_LH, f_RHT, f_LFT, f_RFT [l_B].
    """

    widths: np.ndarray
    degree: int
    states: np.ndarray
    controls: np.ndarray
    footfalls: np.ndarray

    @classmethod
    def from_samples(
        cls,
        widths: np.ndarray,
        degree: int,
        footfalls: np.ndarray,
        states_at: Callable[[np.ndarray], np.ndarray],
        controls_at: Callable[[np.ndarray], np.ndarray],
    ) -> CollocatedStride:
        """A stride on the mesh ``widths`` whose columns are ``states_at`` / ``controls_at``
        evaluated at the mesh's state and control times."""
        mesh = cls(
            np.asarray(widths, dtype=float),
            degree,
            np.zeros((0, 0)),
            np.zeros((0, 0)),
            np.array(footfalls, dtype=float),
        )
        return replace(
            mesh, states=states_at(mesh.state_times), controls=controls_at(mesh.control_times)
        )

    @property
    def scheme(self) -> RadauScheme:
        return RadauScheme(self.degree)

    @property
    def interval_starts(self) -> np.ndarray:
        """(N + 1,) mesh points, from 0 to 1."""
        return np.concatenate([[0.0], np.cumsum(self.widths)])

    @property
    def state_times(self) -> np.ndarray:
        """(N d + 1,) times t' of the state columns."""
        starts = self.interval_starts[:-1]
        tau = self.scheme.points[1:]
        return np.concatenate([[0.0], (starts[:, None] + self.widths[:, None] * tau).ravel()])

    @property
    def control_times(self) -> np.ndarray:
        """(N d,) times t' of the control columns (the Radau points)."""
        return self.state_times[1:]

    def _locate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = np.clip(np.asarray(t, dtype=float), 0.0, 1.0)
        edges = self.interval_starts
        k = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, len(self.widths) - 1)
        return k, (t - edges[k]) / self.widths[k]

    def sample_states(self, t) -> np.ndarray:
        """(16, len(t)) states from each interval's collocation polynomial."""
        k, tau = self._locate(t)
        d = self.degree
        basis = self.scheme.state_basis(tau)  # (n, d + 1)
        cols = k[:, None] * d + np.arange(d + 1)[None, :]
        return np.einsum("snj,nj->sn", self.states[:, cols], basis)

    def sample_controls(self, t) -> np.ndarray:
        """(n_u, len(t)) controls from each interval's polynomial through its Radau points."""
        k, tau = self._locate(t)
        d = self.degree
        basis = self.scheme.control_basis(tau)  # (n, d)
        cols = k[:, None] * d + np.arange(d)[None, :]
        return np.einsum("unj,nj->un", self.controls[:, cols], basis)

    def dense_times(self, per_interval: int = 8) -> np.ndarray:
        """Sample times with ``per_interval`` points in each mesh interval, plus t' = 1."""
        tau = np.arange(per_interval) / per_interval
        starts = self.interval_starts[:-1]
        return np.append((starts[:, None] + self.widths[:, None] * tau).ravel(), 1.0)
