"""L-sequences: fixed-length windows of the five sensor channels (paper 2.2).

The paper samples subsequences of length L "uniformly" from the recorded data. Before any
window is compared with another, the channels must share a scale (docs/method.md, "L-sequences
and the alphabet"):

- heading is unwrapped and taken relative to the window's first sample, because the absolute
  heading says where the robot happened to face, not what the action did;
- the four velocities are standardised by their *global* mean and standard deviation over the
  whole set (scaling each window by itself would erase speed, which is what tells "slow" from
  "fast");
- the heading change is divided by the global standard deviation of within-window heading
  changes (over the non-overlapping windows of length L of every experience).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .checks import DiscreteActionsError, Seed, check_int, check_random_state
from .experiences import ExperienceSet


@dataclass(frozen=True)
class Scaler:
    """Global scaling of the channels: heading change by ``heading_scale``, velocities by
    ``(x - mean) / std``."""

    L: int
    mean: np.ndarray  # (4,) velocities
    std: np.ndarray  # (4,)
    heading_scale: float

    def scale(self, windows: np.ndarray) -> np.ndarray:
        """Scale raw windows (..., L, 5) whose heading column is already relative."""
        out = np.empty_like(windows, dtype=np.float64)
        out[..., 0] = windows[..., 0] / self.heading_scale
        out[..., 1:] = (windows[..., 1:] - self.mean) / self.std
        return out

    def unscale(self, windows: np.ndarray) -> np.ndarray:
        """Back to physical units (heading change in degrees, velocities in mm/s, deg/s)."""
        out = np.empty_like(windows, dtype=np.float64)
        out[..., 0] = windows[..., 0] * self.heading_scale
        out[..., 1:] = windows[..., 1:] * self.std + self.mean
        return out


def _unwrap_deg(heading: np.ndarray) -> np.ndarray:
    return np.degrees(np.unwrap(np.radians(heading)))


def unwrapped(es: ExperienceSet) -> np.ndarray:
    """The samples with the heading column unwrapped (degrees) within each experience."""
    out = es.samples.copy()
    for a, b in zip(es.offsets[:-1], es.offsets[1:]):
        out[a:b, 0] = _unwrap_deg(es.samples[a:b, 0])
    return out


def valid_starts(es: ExperienceSet, L: int) -> np.ndarray:
    """Global sample indices where a window of length ``L`` fits inside one experience."""
    L = check_L(es, L)
    return np.concatenate([np.arange(a, b - L + 1) for a, b in zip(es.offsets[:-1], es.offsets[1:])])


def tiling_starts(es: ExperienceSet, L: int, stride: int | None = None) -> list[np.ndarray]:
    """Per experience, the starts of its windows of length ``L`` every ``stride`` samples."""
    L = check_L(es, L)
    stride = L if stride is None else check_int("stride", stride, 1, L)
    return [np.arange(a, b - L + 1, stride) for a, b in zip(es.offsets[:-1], es.offsets[1:])]


def check_L(es: ExperienceSet, L: int) -> int:
    """``L`` as an int in [2, the shortest experience's length]."""
    L = check_int("L", L, 2)
    shortest = int(es.lengths.min())
    if L > shortest:
        raise DiscreteActionsError(f"L must be at most {shortest} (the shortest experience), got {L}")
    return L


def n_windows(es: ExperienceSet, L: int) -> int:
    """How many (experience, start) pairs a window of length ``L`` fits: len(valid_starts)."""
    return int(np.sum(es.lengths - check_L(es, L) + 1))


def raw_windows(data: np.ndarray, starts: np.ndarray, L: int) -> np.ndarray:
    """Windows (n, L, 5) of ``data`` (unwrapped samples) with heading relative to the start."""
    idx = starts[:, None] + np.arange(L)[None, :]
    w = data[idx]
    w[..., 0] -= w[:, :1, 0]
    return w


def fit_scaler(es: ExperienceSet, L: int, data: np.ndarray | None = None) -> Scaler:
    """Global scaling statistics of ``es`` for windows of length ``L``."""
    data = unwrapped(es) if data is None else data
    vel = data[:, 1:]
    std = vel.std(axis=0)
    std[std == 0] = 1.0
    tiles = raw_windows(data, np.concatenate(tiling_starts(es, L)), L)
    heading_scale = float(tiles[..., 0].std()) or 1.0
    return Scaler(L=L, mean=vel.mean(axis=0), std=std, heading_scale=heading_scale)


@dataclass(frozen=True)
class Sequences:
    """The sampled L-sequences: ``X`` (M, L, 5) scaled, the global sample index where each
    starts, and the ``scaler`` that scaled them (the alphabet is learned from ``X``)."""

    X: np.ndarray
    starts: np.ndarray
    scaler: Scaler


def sample(es: ExperienceSet, L: int = 50, M: int = 2400, seed: Seed = 0) -> Sequences:
    """Sample ``M`` scaled L-sequences uniformly over all valid (experience, start) pairs."""
    L = check_L(es, L)
    starts_all = valid_starts(es, L)
    M = check_int("M", M, 1, len(starts_all))
    rng = check_random_state(seed)
    starts = np.sort(rng.choice(starts_all, size=M, replace=False))
    data = unwrapped(es)
    scaler = fit_scaler(es, L, data)
    return Sequences(scaler.scale(raw_windows(data, starts, L)), starts, scaler)


def tile(es: ExperienceSet, scaler: Scaler, stride: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Every experience cut into scaled windows of length ``scaler.L`` (paper 2.2, tokenizing).

    Returns (windows (n_windows, L, 5), the experience index of each window).
    """
    per_exp = tiling_starts(es, scaler.L, stride)
    starts = np.concatenate(per_exp)
    owner = np.concatenate([np.full(len(s), i) for i, s in enumerate(per_exp)])
    return scaler.scale(raw_windows(unwrapped(es), starts, scaler.L)), owner


def window(es: ExperienceSet, scaler: Scaler, experience: int, start: int = 0) -> np.ndarray:
    """One scaled window (L, 5) of ``experience`` from sample ``start``, as the clustering sees it."""
    experience = check_int("experience", experience, 0, es.n - 1)
    start = check_int("start", start, 0, int(es.lengths[experience]) - scaler.L)
    a = int(es.offsets[experience]) + start
    # Only differences within the window matter once heading is relative to its start, so
    # unwrapping the window alone gives what unwrapping the whole experience would.
    piece = es.samples[a : a + scaler.L].copy()
    piece[:, 0] = _unwrap_deg(piece[:, 0])
    return scaler.scale(raw_windows(piece, np.array([0]), scaler.L))[0]


def delayed(x: np.ndarray, d: int) -> np.ndarray:
    """The window ``x`` (L, channels) with its motion starting ``d`` samples later, the first
    sample held meanwhile: the same motion, out of step (what DTW forgives, paper 2.2)."""
    x = np.asarray(x)
    d = check_int("d", d, 0, len(x) - 1)
    return np.concatenate([np.repeat(x[:1], d, axis=0), x[: len(x) - d]])
