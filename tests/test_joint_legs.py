"""The legs from and back to home in joint space: faster than the task-space legs, and within the rule."""

from __future__ import annotations

import numpy as np
import pytest

from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.planning.joint_legs import SAMPLES, keeps_rule
from fibo_qp.planning.prepare import prepare


@pytest.fixture(scope="module")
def plans() -> tuple:
    return prepare("FIBO", overrides={"trajectory": {"home_legs": "joint"}}), prepare("FIBO")


def test_fibo_legs_go_in_joint_space_and_are_faster(plans: tuple) -> None:
    joint, task = plans
    for i in (0, -1):
        assert joint.moves[i].reached_in_joint_space and not task.moves[i].reached_in_joint_space
        assert joint.moves[i].duration < task.moves[i].duration - 0.01  # 0.935 vs 0.955 s, 0.964 vs 0.991 s
    assert [m.duration for m in joint.moves[1:-1]] == [m.duration for m in task.moves[1:-1]]  # the rest unchanged


def test_joint_legs_keep_the_rule_ranges_and_speeds_along_their_reference(plans: tuple) -> None:
    job = plans[0]
    robot, canvas = job.robot, job.canvas
    fk = ForwardKinematics(robot)
    for move, anchor in ((job.moves[0], job.moves[0].end), (job.moves[-1], job.moves[-1].start)):
        ts = np.linspace(0.0, move.duration, 3001)
        refs = [move.joint_reference(t) for t in ts]
        qs, dqs = np.array([r.q for r in refs]), np.array([r.dq for r in refs])
        np.testing.assert_allclose(qs[0], move.q_start, atol=1e-9)
        np.testing.assert_allclose(qs[-1], move.q_end, atol=1e-9)
        assert np.all(qs >= robot.q_lower) and np.all(qs <= robot.q_upper)
        assert np.all(np.abs(dqs) <= np.asarray(robot.velocity_limit) * (1 + 1e-9))
        pts = np.array([fk.position(q) for q in qs])
        h = pts[:, 2] - canvas.origin[2]
        r = np.linalg.norm(pts[:, :2] - anchor[:2], axis=1)
        assert np.all(h[r > canvas.lift] >= canvas.lift - 1e-9)  # lift up, farther than lift from the stroke end
        assert np.all(r[h <= 1.5e-3] <= 1e-4 + 1e-9)  # leaves / meets the plane along the normal: no ink off the end
        assert np.all(h >= -1e-9)


def test_a_straight_joint_line_off_fibo_s_last_stroke_is_refused(plans: tuple) -> None:
    job = plans[1]
    move = job.moves[-1]  # the task-space way home, off the O's end
    line = move.q_start + np.linspace(0.0, 1.0, SAMPLES + 1)[:, None] * (move.q_end - move.q_start)
    fk = ForwardKinematics(job.robot)
    assert not keeps_rule(fk, job.robot, line, move.start, job.canvas)  # leaves at a slant: ink off the end
    bent = plans[0].moves[-1]
    assert keeps_rule(fk, job.robot, bent.q(np.linspace(0.0, 1.0, SAMPLES + 1)[:, None]), move.start, job.canvas)
