"""The scheduler's finite-state machine on a small plan with fake events, and the proximity detector."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from fibo_qp.scheduling.proximity import ProximityDetector
from fibo_qp.scheduling.scheduler import Scheduler, State


@dataclass
class FakeMove:
    kind: str
    start: np.ndarray
    end: np.ndarray
    duration: float = 1.0
    letter: str = "I"
    stroke: int = 0


def plan() -> list[FakeMove]:
    pts = [np.array([x, 0.0, 0.0]) for x in range(6)]
    kinds = ["travel", "lower", "draw", "raise", "home"]
    return [FakeMove(k, pts[i], pts[i + 1]) for i, k in enumerate(kinds)]


def test_walks_the_plan_then_done() -> None:
    moves = plan()
    s = Scheduler(moves)
    assert s.state is State.IDLE
    out = s.start()
    assert out.enable is True
    assert out.via_points is not None and out.via_points.index == 0
    np.testing.assert_array_equal(out.via_points.p_i, moves[0].start)
    np.testing.assert_array_equal(out.via_points.p_f, moves[0].end)
    seen = [s.state]
    for i in range(1, len(moves)):
        out = s.on_reached()
        assert out.via_points is not None and out.via_points.index == i
        assert out.enable is None
        seen.append(s.state)
    assert seen == [State.TRAVEL, State.LOWER, State.DRAW, State.RAISE, State.HOME]
    out = s.on_reached()
    assert s.state is State.DONE and out.enable is False and out.via_points is None
    assert s.on_reached().via_points is None  # nothing after DONE


def test_timeout_faults_and_disables() -> None:
    s = Scheduler(plan())
    s.start()
    s.on_reached()
    out = s.on_timeout(2.5)
    assert s.state is State.FAULT
    assert out.enable is False
    assert "via point 1 (lower of letter 'I' stroke 0)" in s.fault_reason
    assert "not reached after 2.500 s" in s.fault_reason
    assert s.on_reached().via_points is None
    assert s.on_timeout(3.0).enable is None  # a second fault changes nothing


def test_start_twice_is_an_error() -> None:
    s = Scheduler(plan())
    s.start()
    with pytest.raises(RuntimeError):
        s.start()


def test_proximity_reports_once_per_target() -> None:
    det = ProximityDetector("task", epsilon=1e-3)
    q = np.zeros(3)
    det.set_target(np.array([1.0, 0.0, 0.0]))
    assert not det.check(np.array([0.99, 0.0, 0.0]), q)
    assert det.check(np.array([0.9995, 0.0, 0.0]), q)
    assert not det.check(np.array([1.0, 0.0, 0.0]), q)  # already reported
    det.set_target(np.array([2.0, 0.0, 0.0]))
    assert det.check(np.array([2.0, 0.0005, 0.0]), q)


def test_proximity_joint_space() -> None:
    det = ProximityDetector("joint", epsilon_joint=0.01)
    det.set_target(np.zeros(3), q_f=np.array([0.1, 0.2, 0.3]))
    assert not det.check(np.zeros(3), np.array([0.1, 0.2, 0.32]))
    assert det.check(np.zeros(3), np.array([0.1, 0.2, 0.305]))
    with pytest.raises(ValueError, match="needs the via point's joint configuration"):
        det.set_target(np.zeros(3))


def test_proximity_joint_move_in_task_mode() -> None:
    det = ProximityDetector("task", epsilon=1e-3, epsilon_joint=0.01)
    p = np.array([1.0, 0.0, 0.0])
    det.set_target(p, q_f=np.array([0.5, 0.0, 0.0]), joint=True)  # the pen stays put while the arm turns
    assert not det.check(p, np.zeros(3))
    assert det.check(p, np.array([0.495, 0.0, 0.0]))
    det.set_target(p)  # back to task space
    assert det.check(p, np.zeros(3))
