"""Timing along the joint path: α(t) as a chain of Ruckig profiles, each within every limit along its piece.

Why this method. One pair of α limits (V, A) for a whole move is set by its slowest stretch and by sufficient
conditions that add the worst curvature term to the worst slope term; near a singular pose, or on a tight arc, the
whole move pays for one spot. Here the limits are met locally, on a fine grid s_k (every 0.5 mm, both sides of each
join). With x = α̇² and u = α̈, every limit is linear in (u, x) at each s (n joints, limits scaled by
``joint_limit_margin``; the pen on a path with |p′| constant, so that p′ ⊥ p″)::

    q′_j² x ≤ v_j²,   |q′_j u + q″_j x| ≤ a_j,   |p′|² x ≤ v_pen²,   ‖(|p′| u, |p″| x)‖ ≤ a_pen

(the last as 17 tangent lines of the circle, shrunk by cos(π/32) so that the polygon lies inside it).

1. The speed limit x̄_k (the largest x with some admissible u) and the time-optimal profile x*_k: between grid
   points u is constant, x_{k+1} = x_k + 2u_kΔs_k; a backward pass computes, from the end at rest, the largest x_k
   from which the move can still stop within the limits (each step a closed-form minimum over the constraint lines,
   since the set of x that can reach the next interval [0, x̄_{k+1}] is an interval starting at 0); a forward pass
   from rest then takes the largest admissible u at each step (TOPP by reachability, as TOPP-RA, with a closed form
   in place of its LPs). Its α̈ jumps, and it is not what the move runs: it shows where the move is slow and how
   fast it can join one stretch to the next.
2. :func:`fibo_qp.timing.pieces.plan_pieces` cuts the path where that speed limit changes, gives each piece the
   α̇, α̈ and α⃛ limits that keep every joint and the pen within bounds all along it (α⃛ from ``pen_jerk``: the pen's
   tangential jerk L·α⃛), and chooses the join velocities.
3. :class:`~fibo_qp.trajectory.chained.ChainedRuckigProfile` plans one Ruckig profile per piece (jerk-limited,
   time-optimal, α̈ = 0 and α̇ continuous at the joins, at rest at both ends of the move).
4. The chain is checked at every phase switch of every piece and every 2 ms against every limit (q′, q″
   interpolated linearly between grid points). The pieces' limits already guarantee that, but for the ~1e-10 s
   spent between the two grid points of a join pair; an excess tightens the limits around it and the steps run
   again, and one that tightening does not reduce is settled by a uniform slow-down.

Against the time-optimal x* (no jerk limit) the chain takes 6 % longer on FIBO's strokes: the jerk limit, one α̈
limit per piece for all its speeds, and α̈ back to zero at every join. Smoothing x* itself (a moving average of
α(t)) was the earlier method, about 2 % faster, but α(t) must come from Ruckig.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from fibo_qp.timing.pieces import plan_pieces
from fibo_qp.trajectory.chained import ChainedRuckigProfile
from fibo_qp.trajectory.moves import TrajectoryError

if TYPE_CHECKING:
    from fibo_qp.timing.samples import JointPathSamples
    from fibo_qp.timing.settings import JointLimits, TimingSettings

PEN_ACC_SIDES = 16  # the pen acceleration circle is bounded by PEN_ACC_SIDES + 1 tangent lines over a half turn
_VERIFY_TOL = 1e-3  # excess over a limit, as a fraction, that the check tolerates
MAX_MOVE_DURATION = 3600.0
"""The longest move that is timed [s]: a longer one comes from limits too small (or a duration too long) to mean it
(and its checks, every 2 ms, would not fit in memory)."""


def _check_duration(duration: float, what: str) -> None:
    if not duration <= MAX_MOVE_DURATION:
        raise TrajectoryError(
            f"{what} {duration:.3g} s, over {MAX_MOVE_DURATION:g} s: raise the limits (trajectory.pen_speed, "
            "trajectory.travel_speed, trajectory.pen_acceleration, trajectory.joint_limit_margin) or shorten it"
        )


_ROUNDS = 6  # rounds of local tightening before a uniform slow-down
_WINDOW = 0.01  # [s] extra time on each side of an excess whose grid points are tightened
_CAP_V, _CAP_A, _CAP_J = 1e3, 1e6, 1e9  # α̇ [1/s], α̈ [1/s²], α⃛ [1/s³] caps for a move that does not move


@dataclass(frozen=True)
class PathTimingInfo:
    """What timed a move, for the report and the tests.

    Attributes:
        peaks: Per channel (``"joint_1 velocity"``, ``"joint_1 acceleration"``, ..., ``"pen speed"``,
            ``"pen acceleration"``): the largest share of its limit the move uses (joints: of margin × limit).
        binding: The channel with the largest peak.
        pieces: Ruckig pieces in the move's chain.
        rounds: Passes run (1 when the first chain held).
        slowdown: Uniform time stretch applied at the end (1.0 when none was needed).
    """

    peaks: dict[str, float]
    binding: str
    pieces: int
    rounds: int
    slowdown: float


def _names(limits: JointLimits, n: int) -> list[str]:
    names = getattr(limits, "joint_names", None)
    return list(names) if names is not None and len(names) == n else [f"joint {j + 1}" for j in range(n)]


def constraint_rows(
    samples: JointPathSamples, limits: JointLimits, settings: TimingSettings, scale: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The limits at each grid point as rows a·u + b·x ≤ c and a cap x ≤ x_cap (module docstring).

    Args:
        samples: The joint path on the grid.
        limits: Joint limits.
        settings: Pen limits and joint margin.
        scale: Per grid point, a factor in (0, 1] on every limit (1: the limit as configured).

    Returns:
        a, b, c of shape (N + 1, m) and x_cap of shape (N + 1,).
    """
    m = settings.joint_limit_margin
    vj = m * np.asarray(limits.velocity_limit, dtype=float)  # (n,) [rad/s]
    aj = m * np.asarray(limits.acceleration_limit, dtype=float)  # (n,) [rad/s²]
    dq, d2q = samples.dq, samples.d2q  # (N + 1, n)
    sc = scale[:, None]
    th = np.linspace(0.0, math.pi, PEN_ACC_SIDES + 1)
    a_pen = settings.pen_acceleration * math.cos(math.pi / (2 * PEN_ACC_SIDES))
    ones = np.ones((len(scale), 1))
    a = np.hstack([dq, -dq, samples.dp_norm[:, None] * np.cos(th), ones, -ones])
    b = np.hstack([d2q, -d2q, samples.d2p_norm[:, None] * np.sin(th), 0 * ones, 0 * ones])
    c = np.hstack([aj * sc, aj * sc, a_pen * sc * np.ones_like(th), _CAP_A * ones, _CAP_A * ones])
    with np.errstate(divide="ignore"):
        v_cap = np.where(np.abs(dq) > 0, vj * sc / np.abs(dq), np.inf).min(axis=1)
        pen_cap = np.where(samples.dp_norm > 0, settings.pen_speed * scale / samples.dp_norm, np.inf)
    x_cap = np.minimum(np.minimum(v_cap, pen_cap), _CAP_V) ** 2
    return a, b, c, x_cap


def _lines(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, x_cap: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The rows as bounds on u: u ≥ al_lo + be_lo·x and u ≤ al_hi + be_hi·x, and the speed limit x̄ (shape (N + 1,))."""
    tiny = 1e-12
    lo, hi = a < -tiny, a > tiny
    with np.errstate(divide="ignore", invalid="ignore"):
        al_lo = np.where(lo, c / a, -np.inf)
        be_lo = np.where(lo, -b / a, 0.0)
        al_hi = np.where(hi, c / a, np.inf)
        be_hi = np.where(hi, -b / a, 0.0)
        flat = ~(lo | hi) & (b > 0)  # rows on x alone
        x_cap = np.minimum(x_cap, np.where(flat, c / np.where(flat, b, 1.0), np.inf).min(axis=1))
        # Largest x with some admissible u: every lower line below every upper line (the pairs of a lower and an
        # upper bound; of the others' columns, e.g. a pen row that bounds u from one side only, every pair is inf).
        low, up = lo.any(axis=0), hi.any(axis=0)
        num = al_hi[:, None, up] - al_lo[:, low, None]
        den = be_lo[:, low, None] - be_hi[:, None, up]
        pair = np.where(den > 0, num / np.where(den > 0, den, 1.0), np.inf)
    x_bar = np.minimum(x_cap, pair.reshape(len(a), -1).min(axis=1, initial=np.inf))
    return al_lo, be_lo, al_hi, be_hi, x_bar


def speed_limit(a: np.ndarray, b: np.ndarray, c: np.ndarray, x_cap: np.ndarray) -> np.ndarray:
    """x̄_k: the largest α̇² [1/s²] at each grid point with some admissible α̈, under a·u + b·x ≤ c, x ≤ x_cap."""
    return _lines(a, b, c, x_cap)[4]


def fastest_velocity(s: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray, x_cap: np.ndarray) -> np.ndarray:
    """x_k = α̇² at each grid point of the fastest rest-to-rest profile under a·u + b·x ≤ c, x ≤ x_cap.

    Args:
        s: Grid, shape (N + 1,), increasing.
        a, b, c: Rows, shape (N + 1, m), with c ≥ 0 (standing still is always allowed).
        x_cap: Shape (N + 1,).

    Returns:
        x, shape (N + 1,), x_0 = x_N = 0.
    """
    return _fastest(s, _lines(a, b, c, x_cap))


def _fastest(s: np.ndarray, lines: tuple[np.ndarray, ...]) -> np.ndarray:
    """:func:`fastest_velocity` on the rows as :func:`_lines` gives them (left unchanged)."""
    al_lo, be_lo, al_hi, be_hi, mvc = lines
    ds = np.diff(s)
    n = len(ds)
    # Also keep x_{k+1} = x_k + 2Δs·u ≥ 0 reachable with the largest u.
    g = 1.0 + 2.0 * ds[:, None] * be_hi[:-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        keep = np.where(g < 0, 2.0 * ds[:, None] * al_hi[:-1] / -np.where(g < 0, g, -1.0), np.inf).min(axis=1)
    caps = [*np.minimum(mvc[:-1], keep).tolist(), float(mvc[-1])]
    slope = 1.0 + 2.0 * ds[:, None] * be_lo[:-1]  # (N, m)
    off = 2.0 * ds[:, None] * al_lo[:-1]
    # The two passes step one grid point at a time on a few lines each: Python floats (the same IEEE operations as
    # numpy's, without its per-call cost), on the lines that bound something (a row with slope <= 0, or not a lower
    # bound, bounds no x; one not an upper bound, no u).
    off_k, at = _by_point(off, (slope > 0) & (off > -np.inf))
    inv_k, _ = _by_point(1.0 / np.where(slope > 0, slope, 1.0), (slope > 0) & (off > -np.inf))
    top = [0.0] * (n + 1)  # largest x from which the move can still stop at the end
    for k in range(n - 1, -1, -1):
        t, lines_k = top[k + 1], zip(off_k[at[k] : at[k + 1]], inv_k[at[k] : at[k + 1]], strict=True)
        top[k] = max(0.0, min(caps[k], min([(t - o) * i for o, i in lines_k], default=math.inf)))
    hi = al_hi[:-1] < np.inf
    (al_k, at), (be_k, _) = _by_point(al_hi[:-1], hi), _by_point(be_hi[:-1], hi)
    x, steps = [0.0] * (n + 1), ds.tolist()
    for k in range(n):
        xk, d, lines_k = x[k], steps[k], zip(al_k[at[k] : at[k + 1]], be_k[at[k] : at[k + 1]], strict=True)
        u = min(min([a + b * xk for a, b in lines_k], default=math.inf), (top[k + 1] - xk) / (2.0 * d))
        x[k + 1] = min(max(xk + 2.0 * d * u, 0.0), top[k + 1])
    x[n] = 0.0
    return np.array(x)


def _by_point(values: np.ndarray, mask: np.ndarray) -> tuple[list[float], list[int]]:
    """``values[mask]`` as one list, grid point after grid point, and where each point's share starts (and the end)."""
    return values[mask].tolist(), [0, *np.cumsum(mask.sum(axis=1)).tolist()]


def usage(
    samples: JointPathSamples,
    limits: JointLimits,
    settings: TimingSettings,
    s: np.ndarray,
    ds: np.ndarray,
    dds: np.ndarray,
) -> tuple[np.ndarray, list[str]]:
    """Share of each limit used at path states (α, α̇, α̈) = (s, ds, dds), q′ and q″ interpolated on the grid.

    Returns:
        The shares, shape (k, 2n + 2) (joint velocities, joint accelerations, pen speed, pen acceleration; joints
        against margin × limit), and the channel names.
    """
    m = settings.joint_limit_margin
    vj = m * np.asarray(limits.velocity_limit, dtype=float)
    aj = m * np.asarray(limits.acceleration_limit, dtype=float)
    grid = samples.s
    dq = np.column_stack([np.interp(s, grid, col) for col in samples.dq.T])
    d2q = np.column_stack([np.interp(s, grid, col) for col in samples.d2q.T])
    dp = np.interp(s, grid, samples.dp_norm)
    d2p = np.interp(s, grid, samples.d2p_norm)
    x = ds * ds
    vel = np.abs(dq * ds[:, None]) / vj
    acc = np.abs(dq * dds[:, None] + d2q * x[:, None]) / aj
    pen_v = dp * ds / settings.pen_speed
    pen_a = np.hypot(dp * dds, d2p * x) / settings.pen_acceleration
    names = _names(limits, dq.shape[1])
    channels = [f"{j} velocity" for j in names] + [f"{j} acceleration" for j in names]
    return np.column_stack([vel, acc, pen_v, pen_a]), [*channels, "pen speed", "pen acceleration"]


def time_path(
    samples: JointPathSamples,
    limits: JointLimits,
    settings: TimingSettings,
    minimum_duration: float | None = None,
) -> tuple[ChainedRuckigProfile, PathTimingInfo]:
    """The fastest chain of Ruckig profiles along the sampled joint path within every limit (module docstring).

    Args:
        samples: The path's joint image on a fine grid (:func:`fibo_qp.timing.linear.sample_joint_path`).
        limits: Joint velocity and acceleration limits.
        settings: Pen limits, pen jerk (sets the α jerk limit), joint margin.
        minimum_duration: Requested duration [s]: the profile is stretched to it if it is shorter.

    Returns:
        The profile, and what timed it.
    """
    if minimum_duration is not None:
        _check_duration(minimum_duration, "the duration asked is")
    s = samples.s
    length = float(samples.dp_norm.max()) if len(s) else 0.0
    jerk = min(settings.pen_jerk / length, _CAP_J) if length > 0 else _CAP_J
    scale = np.ones(len(s))
    rounds, slowdown, previous = 0, 1.0, math.inf
    while True:
        rounds += 1
        rows = constraint_rows(samples, limits, settings, scale)
        lines = _lines(*rows)
        plan = plan_pieces(s, rows, _fastest(s, lines), lines[4], jerk)
        profile = ChainedRuckigProfile(plan.breaks, plan.velocities, plan.limits)
        _check_duration(profile.duration, "the move would take")
        t = profile.check_times()
        share, names = usage(samples, limits, settings, *profile.sample(t))
        rho = share.max(axis=1)
        worst = float(rho.max())
        if worst <= 1.0 + _VERIFY_TOL:
            break
        if rounds > _ROUNDS or worst - 1.0 > 0.75 * (previous - 1.0):
            # Tightening does not help: stretch time, which divides velocities by the factor, accelerations by its
            # square.
            n = share.shape[1] // 2 - 1  # joints
            vel = np.concatenate([share[:, :n], share[:, 2 * n : 2 * n + 1]], axis=1).max()
            acc = np.concatenate([share[:, n : 2 * n], share[:, 2 * n + 1 :]], axis=1).max()
            slowdown = max(1.0, float(vel), math.sqrt(float(acc))) * (1.0 + 1e-6)
            break
        previous = worst
        over = rho > 1.0 + _VERIFY_TOL / 2
        lo = profile.sample(t[over] - _WINDOW)[0]
        hi = profile.sample(t[over] + _WINDOW)[0]
        i0 = np.searchsorted(s, lo, side="left")
        i1 = np.searchsorted(s, hi, side="right")
        need = np.ones(len(s))
        for k0, k1, r in zip(i0, i1, rho[over], strict=True):
            need[k0:k1] = np.maximum(need[k0:k1], r)
        scale = scale / need
    if slowdown > 1.0 or minimum_duration is not None:
        profile = ChainedRuckigProfile(plan.breaks, plan.velocities, plan.limits, minimum_duration, slowdown)
        _check_duration(profile.duration, "the move would take")
        share, names = usage(samples, limits, settings, *profile.sample(profile.check_times()))
    peaks = {n: float(p) for n, p in zip(names, share.max(axis=0), strict=True)}
    binding = max(peaks, key=lambda k: peaks[k])
    return profile, PathTimingInfo(peaks, binding, len(profile.pieces), rounds, slowdown)
