"""Timing from the limits: α(t) for a move that keeps every joint and the pen within bounds along its whole path.

Along a path p(s) with joint image q(s) = IPK(p(s)), a profile α(t) gives q̇ = q′(α)·α̇ and q̈ = q′·α̈ + q″·α̇².
Here q′ = J⁻¹p′ and q″ = J⁻¹(p″ − J̇q′), with J̇q′ = (dJ/ds)·q′ by a central difference of the Jacobian along q′
(step 1e-6 rad): both are evaluated at each sample (to ~1e-9), not taken as finite differences of the sampled q(s).

Linear moves (:func:`time_linear`) are timed along the path: the joint image is sampled on a fine grid
(:func:`path_grid`: at most :data:`GRID_SPACING` apart, at least ``samples_per_segment`` intervals per segment, both
sides of every join of a :class:`~fibo_qp.path_chain.PathChain`), and :func:`fibo_qp.path_timing.time_path` gives
α(t) as a chain of Ruckig profiles, one per piece of the path, each with the α limits that meet every joint and pen
limit all along its piece (limits on the joints scaled by ``joint_limit_margin``): slow only where the path needs it.

The earlier rule, one pair of α limits (V, A) for a whole move from sufficient conditions at every sample::

    |q′_j|·V ≤ v_j,      |q′_j|·A + |q″_j|·V² ≤ a_j,

(and likewise for the pen), with V chosen to minimise the Ruckig duration, stays available as :func:`alpha_limits`
and :func:`time_linear_uniform`, for comparison. Joint moves (:func:`time_joint`) use it with q′ = q_f − q_i and
q″ = 0, where it is exact, and a jerk limit that ramps the acceleration in pen_acceleration / pen_jerk seconds.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import yaml

from fibo_qp.errors import ConfigError
from fibo_qp.path_timing import time_path
from fibo_qp.trajectory import AlphaLimits, AlphaProfile, JointMove, LinearMove, PathLike, TrajectoryError

DEFAULTS_PATH = Path(__file__).resolve().parent / "defaults.yaml"
# α limits when nothing limits them (a move that does not move): velocity [1/s], acceleration [1/s²], jerk [1/s³].
_CAP_V, _CAP_A, _CAP_J = 1e3, 1e6, 1e9
_JAC_STEP = 1e-6  # [rad] configuration step of the Jacobian's directional derivative
_GRID = 24  # candidate α velocity limits per refinement round
GRID_SPACING = 5e-4
"""Largest distance [m] along the path between two samples of a linearly timed move (see :func:`path_grid`)."""
_JOIN_STEP = 1e-9  # path parameter between the two samples on either side of a join


class JointLimits(Protocol):
    """Per-joint limits (a :class:`fibo_qp.robot.Robot` is one)."""

    velocity_limit: np.ndarray  # (n,) [rad/s]
    acceleration_limit: np.ndarray  # (n,) [rad/s²]


@dataclass(frozen=True)
class TimingSettings:
    """The ``trajectory:`` section of the configuration (defaults.yaml documents each key).

    Attributes:
        pen_speed: Pen speed limit [m/s].
        pen_acceleration: Pen acceleration limit [m/s²].
        pen_jerk: Pen jerk limit [m/s³].
        joint_limit_margin: Fraction of each joint's velocity and acceleration limit timing may use, in (0, 1].
        samples_per_segment: Intervals sampled along a path to time it (≥ 1; both ends are sampled).

    Raises:
        ConfigError: A value is out of range (the message names the key).
    """

    pen_speed: float
    pen_acceleration: float
    pen_jerk: float
    joint_limit_margin: float
    samples_per_segment: int

    def __post_init__(self) -> None:
        for key in ("pen_speed", "pen_acceleration", "pen_jerk"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ConfigError(f"trajectory.{key}: must be a positive finite number, not {value!r}")
        m = self.joint_limit_margin
        if isinstance(m, bool) or not isinstance(m, (int, float)) or not 0 < m <= 1:
            raise ConfigError(f"trajectory.joint_limit_margin: must be in (0, 1], not {m!r}")
        n = self.samples_per_segment
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ConfigError(f"trajectory.samples_per_segment: must be a positive integer, not {n!r}")

    @classmethod
    def from_mapping(cls, section: Mapping[str, Any]) -> TimingSettings:
        """Build from a ``trajectory:`` mapping; missing keys take the packaged defaults, unknown keys are errors.

        Keys of the section that other parts of the program read (those of defaults.yaml that are not fields here,
        such as a pen-up speed the plan reads) are accepted and left to them.
        """
        defaults = _default_section()
        unknown = sorted(set(section) - set(defaults))
        if unknown:
            raise ConfigError(f"trajectory: unknown key(s) {unknown}; known: {sorted(defaults)}")
        merged = {**defaults, **section}
        return cls(**{f.name: merged[f.name] for f in dataclasses.fields(cls)})

    @classmethod
    def default(cls) -> TimingSettings:
        """The packaged defaults (``fibo_qp/defaults.yaml``)."""
        return cls.from_mapping({})


def _default_section() -> dict[str, Any]:
    with DEFAULTS_PATH.open() as f:
        return dict(yaml.safe_load(f)["trajectory"])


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

    Each segment (the whole path, unless it has ``breaks`` as a :class:`~fibo_qp.path_chain.PathChain` does) gets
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
        The move; its ``limits`` is a :class:`~fibo_qp.path_timing.PathTimingInfo`.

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


def time_joint(
    q_start: np.ndarray,
    q_end: np.ndarray,
    limits: JointLimits,
    settings: TimingSettings,
    requested_duration: float | None = None,
) -> JointMove:
    """Time a joint-space move q_start → q_end [rad] from the joint limits (see :func:`time_linear`)."""
    delta = np.abs(np.asarray(q_end, dtype=float) - np.asarray(q_start, dtype=float))[None, :]  # (1, n)
    m = settings.joint_limit_margin
    vlim = m * np.asarray(limits.velocity_limit, dtype=float)
    alim = m * np.asarray(limits.acceleration_limit, dtype=float)
    ramp = settings.pen_acceleration / settings.pen_jerk  # [s]
    names = _joint_names(limits, delta.shape[1])
    lim = _choose(delta, np.zeros_like(delta), vlim, alim, names, np.zeros(1), lambda a: a / ramp)
    profile = AlphaProfile(lim.velocity, lim.acceleration, lim.jerk, requested_duration)
    return JointMove(q_start, q_end, profile, lim)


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
