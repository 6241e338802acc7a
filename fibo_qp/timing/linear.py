"""Timing from the limits: α(t) for a move that keeps every joint and the pen within bounds along its whole path.

Along a path p(s) with joint image q(s) = IPK(p(s)), a profile α(t) gives q̇ = q′(α)·α̇ and q̈ = q′·α̈ + q″·α̇².
Here q′ = J⁻¹p′ and q″ = J⁻¹(p″ − J̇q′), with J̇q′ = (dJ/ds)·q′ by a central difference of the Jacobian along q′
(step 1e-6 rad): both are evaluated at each sample (to ~1e-9), not taken as finite differences of the sampled q(s).

Linear moves (:func:`time_linear`) are timed along the path: the joint image is sampled on a fine grid
(:func:`path_grid`: at most :data:`GRID_SPACING` apart, at least ``samples_per_segment`` intervals per segment, both
sides of every join of a :class:`~fibo_qp.paths.chain.PathChain`), and :func:`fibo_qp.timing.path.time_path` gives
α(t) as a chain of Ruckig profiles, one per piece of the path, each with the α limits that meet every joint and pen
limit all along its piece (limits on the joints scaled by ``joint_limit_margin``): slow only where the path needs it.

The earlier rule, one pair of α limits (V, A) for a whole move from sufficient conditions at every sample::

    |q′_j|·V ≤ v_j,      |q′_j|·A + |q″_j|·V² ≤ a_j,

(and likewise for the pen), with V chosen to minimise the Ruckig duration, stays available as :func:`alpha_limits`
and :func:`time_linear_uniform`, for comparison.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from fibo_qp.timing.path import time_path
from fibo_qp.timing.samples import JointPathSamples, path_grid, sample_joint_path
from fibo_qp.timing.settings import JointLimits, TimingSettings
from fibo_qp.trajectory.moves import AlphaLimits, AlphaProfile, LinearMove, PathLike

# α limits when nothing limits them (a move that does not move): velocity [1/s], acceleration [1/s²], jerk [1/s³].
_CAP_V, _CAP_A, _CAP_J = 1e3, 1e6, 1e9
_GRID = 24  # candidate α velocity limits per refinement round


def alpha_limits(
    samples: JointPathSamples,
    limits: JointLimits,
    settings: TimingSettings,
) -> AlphaLimits:
    """The α limits that keep the joints and the pen within bounds at every sample, chosen for the least time."""
    m = settings.joint_limit_margin
    b = np.column_stack([np.abs(samples.dq), samples.dp_norm])  # (k, n + 1): joints, then the pen
    c = np.column_stack([np.abs(samples.d2q), samples.d2p_norm])
    vlim = np.append(m * np.asarray(limits.velocity_limit, dtype=float), settings.pen_speed)
    alim = np.append(m * np.asarray(limits.acceleration_limit, dtype=float), settings.pen_acceleration)
    names = [*_joint_names(limits, samples.q.shape[1]), "pen"]
    dp_max = float(samples.dp_norm.max())
    jerk = settings.pen_jerk / dp_max if dp_max > 0 else _CAP_J
    return _choose(b, c, vlim, alim, names, samples.s, lambda a: jerk)


def time_linear(
    path: PathLike,
    ipk: Callable[[np.ndarray], np.ndarray],
    jacobian: Callable[[np.ndarray], np.ndarray],
    limits: JointLimits,
    settings: TimingSettings,
    requested_duration: float | None = None,
) -> LinearMove:
    """Time a task-space move along ``path`` from the joint and pen limits, varying its speed along the path.

    Args:
        path: The segment or chain, at constant speed in s (Line, Arc, PathChain).
        ipk: p [m] ↦ q [rad] (e.g. ``AnalyticKinematics.ipk``).
        jacobian: q [rad] ↦ ∂p/∂q [m/rad] (e.g. ``AnalyticKinematics.jacobian``).
        limits: Joint velocity and acceleration limits (e.g. the :class:`~fibo_qp.robot.Robot`).
        settings: Pen limits, joint margin and sample count.
        requested_duration: Desired duration [s]; lengthened if the limits need more (``move.lengthened``).

    Returns:
        The move; its ``limits`` is a :class:`~fibo_qp.timing.path.PathTimingInfo`.

    Raises:
        ReachabilityError: A sample of the path is out of reach (from ``ipk``).
        TrajectoryError: The path crosses a singular configuration.
        ConfigError: ``requested_duration`` is negative.
    """
    samples = sample_joint_path(path, ipk, jacobian, path_grid(path, settings))
    return time_samples(path, samples, limits, settings, requested_duration)


def time_samples(
    path: PathLike,
    samples: JointPathSamples,
    limits: JointLimits,
    settings: TimingSettings,
    requested_duration: float | None = None,
) -> LinearMove:
    """:func:`time_linear` on a joint path already sampled (e.g. on :func:`path_grid`)."""
    profile, info = time_path(samples, limits, settings, requested_duration)
    return LinearMove(path, profile, info)


def time_linear_uniform(
    path: PathLike,
    ipk: Callable[[np.ndarray], np.ndarray],
    jacobian: Callable[[np.ndarray], np.ndarray],
    limits: JointLimits,
    settings: TimingSettings,
    requested_duration: float | None = None,
) -> LinearMove:
    """Time a task-space move with one pair of α limits for the whole path (:func:`alpha_limits`) and Ruckig.

    Arguments and errors as :func:`time_linear` (Ruckig failures raise ``TrajectoryError``); slower wherever one
    stretch of the path is slower than the rest.
    """
    lim = alpha_limits(sample_joint_path(path, ipk, jacobian, settings.samples_per_segment), limits, settings)
    profile = AlphaProfile(lim.velocity, lim.acceleration, lim.jerk, requested_duration)
    return LinearMove(path, profile, lim)


def _joint_names(limits: JointLimits, n: int) -> list[str]:
    names = getattr(limits, "joint_names", None)
    return list(names) if names is not None and len(names) == n else [f"joint {j + 1}" for j in range(n)]


def _choose(
    b: np.ndarray,
    c: np.ndarray,
    vlim: np.ndarray,
    alim: np.ndarray,
    names: list[str],
    s: np.ndarray,
    jerk_of: Callable[[float], float],
) -> AlphaLimits:
    """Pick (V, A, jerk): rows k are samples, columns channels with |x′| = b, |x″| = c and limits vlim, alim."""
    moving = b > 0
    with np.errstate(divide="ignore"):
        vcap = np.where(moving, vlim / np.where(moving, b, 1.0), np.inf)  # (k, m) [1/s]
        ccap = np.where(c > 0, np.sqrt(alim / np.where(c > 0, c, 1.0)), np.inf)
    v_top = min(float(vcap.min()), float(ccap.min()), _CAP_V)

    def acc(v: float) -> np.ndarray:
        return np.where(moving, (alim - c * (v * v)) / np.where(moving, b, 1.0), np.inf)

    def duration(v: float) -> float:
        a = min(float(acc(v).min()), _CAP_A)
        return AlphaProfile(v, a, min(jerk_of(a), _CAP_J)).duration if a > 0 else math.inf

    best_t, v = math.inf, v_top
    grid = v_top * np.arange(1, _GRID + 1) / _GRID
    for _ in range(3):  # a grid, then two finer grids around its best point
        times = [duration(float(x)) for x in grid]
        i = int(np.argmin(times))
        if times[i] < best_t:
            best_t, v = times[i], float(grid[i])
        grid = np.linspace(grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)], _GRID)
    a_all = acc(v)

    def where(row: int) -> str:
        return f" at s={s[row]:.2f}" if s.size > 1 else ""

    a = min(float(a_all.min()), _CAP_A)
    k, j = np.unravel_index(int(np.argmin(vcap)), vcap.shape)
    if v >= _CAP_V:
        v_bound = "none"
    elif v >= float(vcap.min()) * (1 - 1e-9):
        v_bound = f"{names[j]} {'speed' if names[j] == 'pen' else 'velocity'}{where(int(k))}"
    else:
        v_bound = "trade-off with the acceleration limit"
    ka, ja = np.unravel_index(int(np.argmin(a_all)), a_all.shape)
    a_bound = f"{names[ja]} acceleration{where(int(ka))}" if a < _CAP_A else "none"
    return AlphaLimits(v, a, min(jerk_of(a), _CAP_J), v_bound, a_bound)
