"""A path's joint-space image: q(s), q′(s), q″(s) at samples along it (see :mod:`fibo_qp.timing.linear`)."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fibo_qp.errors import FiboQPError
from fibo_qp.timing.settings import TimingSettings
from fibo_qp.trajectory.moves import PathLike, TrajectoryError

_JAC_STEP = 1e-6  # [rad] configuration step of the Jacobian's directional derivative
GRID_SPACING = 5e-4
"""Largest distance [m] along the path between two samples of a linearly timed move (see :func:`path_grid`)."""
_JOIN_STEP = 1e-9  # path parameter between the two samples on either side of a join


@dataclass(frozen=True)
class JointPathSamples:
    """A path and its joint-space image at samples s_k.

    Attributes:
        s: Path parameter, shape (k,).
        q: q(s) [rad], shape (k, n).
        dq: q′(s) = dq/ds [rad], shape (k, n).
        d2q: q″(s) [rad], shape (k, n).
        dp_norm: |p′(s)| [m], shape (k,).
        d2p_norm: |p″(s)| [m], shape (k,).
    """

    s: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    d2q: np.ndarray
    dp_norm: np.ndarray
    d2p_norm: np.ndarray


def sample_joint_path(
    path: PathLike,
    ipk: Callable[[np.ndarray], np.ndarray],
    jacobian: Callable[[np.ndarray], np.ndarray],
    samples: int | np.ndarray,
) -> JointPathSamples:
    """Map points of ``path`` to joint space, with q′ and q″ (module docstring).

    Args:
        path: The path p(s).
        ipk: p [m] ↦ q [rad]; its errors (e.g. ``ReachabilityError``) propagate.
        jacobian: q [rad] ↦ ∂p/∂q [m/rad], square.
        samples: Number of evenly spaced intervals, or the path parameters s_k themselves (e.g. :func:`path_grid`).

    Raises:
        TrajectoryError: The Jacobian is not square, or singular at a sample.
    """
    s = np.linspace(0.0, 1.0, samples + 1) if isinstance(samples, int) else np.asarray(samples, dtype=float)
    try:
        return _sample_all(path, ipk, jacobian, s)
    except _Irregular:  # an error to report: sample by sample, so that it names the first sample at fault
        return _sample_each(path, ipk, jacobian, s)


class _Irregular(Exception):
    """A sample out of reach, a Jacobian not square, or a singular one: :func:`_sample_each` says which."""


def _sample_all(
    path: PathLike,
    ipk: Callable[[np.ndarray], np.ndarray],
    jacobian: Callable[[np.ndarray], np.ndarray],
    s: np.ndarray,
) -> JointPathSamples:
    """:func:`_sample_each`'s arithmetic, the 3x3 solves and products done for all samples at once."""
    dp = np.array([path.d1(sk) for sk in s]).reshape(len(s), 3)
    d2p = np.array([path.d2(sk) for sk in s]).reshape(len(s), 3)
    try:
        q = np.array([np.asarray(ipk(path.point(sk)), dtype=float) for sk in s])
        jac = np.array([np.asarray(jacobian(qk), dtype=float) for qk in q])
        if len(s) == 0 or jac.shape != (len(s), 3, q.shape[1]):
            raise _Irregular
        dq = np.linalg.solve(jac, dp[:, :, None])[:, :, 0]
        h = _JAC_STEP / np.maximum(np.linalg.norm(dq, axis=1), 1e-300)
        ahead = np.array([np.asarray(jacobian(x)) for x in q + h[:, None] * dq])
        behind = np.array([np.asarray(jacobian(x)) for x in q - h[:, None] * dq])
        jdot_dq = ((ahead - behind) @ dq[:, :, None])[:, :, 0] / (2 * h)[:, None]
        d2q = np.linalg.solve(jac, (d2p - jdot_dq)[:, :, None])[:, :, 0]
    except (FiboQPError, np.linalg.LinAlgError):
        raise _Irregular from None
    if not (np.all(np.isfinite(dq)) and np.all(np.isfinite(d2q))):
        raise _Irregular
    return JointPathSamples(s, q, dq, d2q, np.linalg.norm(dp, axis=1), np.linalg.norm(d2p, axis=1))


def _sample_each(
    path: PathLike,
    ipk: Callable[[np.ndarray], np.ndarray],
    jacobian: Callable[[np.ndarray], np.ndarray],
    s: np.ndarray,
) -> JointPathSamples:
    """The samples one by one; raises on the first one at fault (see :func:`sample_joint_path`)."""
    q_rows, dq_rows, d2q_rows, dp_n, d2p_n = [], [], [], [], []
    for sk in s:
        p, dp, d2p = path.point(sk), path.d1(sk), path.d2(sk)
        q = np.asarray(ipk(p), dtype=float)
        jac = np.asarray(jacobian(q), dtype=float)
        if jac.shape != (3, q.size):
            raise TrajectoryError(f"timing needs a square (3, 3) pen Jacobian; got {jac.shape}")
        try:
            dq = np.linalg.solve(jac, dp)
            h = _JAC_STEP / max(float(np.linalg.norm(dq)), 1e-300)
            jdot_dq = (np.asarray(jacobian(q + h * dq)) - np.asarray(jacobian(q - h * dq))) @ dq / (2 * h)
            d2q = np.linalg.solve(jac, d2p - jdot_dq)
        except np.linalg.LinAlgError:
            dq = d2q = np.full(q.size, np.nan)
        if not (np.all(np.isfinite(dq)) and np.all(np.isfinite(d2q))):
            raise TrajectoryError(
                f"the path passes through a singular configuration at s={sk:.3f}, p={np.round(p, 4).tolist()} m, "
                f"q={np.round(q, 3).tolist()} rad: move the stroke away from it"
            )
        q_rows.append(q)
        dq_rows.append(dq)
        d2q_rows.append(d2q)
        dp_n.append(float(np.linalg.norm(dp)))
        d2p_n.append(float(np.linalg.norm(d2p)))
    return JointPathSamples(s, np.array(q_rows), np.array(dq_rows), np.array(d2q_rows), np.array(dp_n), np.array(d2p_n))


def path_grid(path: PathLike, settings: TimingSettings, spacing: float = GRID_SPACING) -> np.ndarray:
    """The path parameters at which a linearly timed move is sampled, shape (k,), from 0 to 1.

    Each segment (the whole path, unless it has ``breaks`` as a :class:`~fibo_qp.paths.chain.PathChain` does) gets
    max(``samples_per_segment``, ⌈length / spacing⌉) equal intervals; each join is sampled on both sides (at
    b − 1e-9 and at b), since the curvature, and so q″, may jump there.

    Args:
        path: The path.
        settings: ``samples_per_segment``.
        spacing: Largest distance [m] between samples.
    """
    breaks = list(getattr(path, "breaks", (0.0, 1.0)))
    length = float(path.length)
    parts = []
    for i, (b0, b1) in enumerate(itertools.pairwise(breaks)):
        n = max(settings.samples_per_segment, math.ceil(length * (b1 - b0) / spacing))
        pts = np.linspace(b0, b1, n + 1)[:-1]
        if i > 0:
            pts = np.concatenate([[b0 - min(_JOIN_STEP, (b0 - breaks[i - 1]) / (4 * n))], pts])
        parts.append(pts)
    return np.concatenate([*parts, [1.0]])
