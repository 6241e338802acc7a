"""``--bag DIR``: a rosbag2 folder (metadata.yaml + one MCAP) read back by mcap-ros2-support (independent of the
rosbags writer) and by rosbags' reader: topics, types, counts, and values equal to trace.csv's."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from fibo_qp.analysis.ink import INK_DISTANCE
from fibo_qp.canvas import Canvas
from fibo_qp.cli import main
from fibo_qp.record.trace import Trace, read_trace
from fibo_qp.strokes import Strokes

TOPICS = {
    "/joint_states": "sensor_msgs/msg/JointState",
    "/reference/joint_states": "sensor_msgs/msg/JointState",
    "/joint_velocity_controller/commands": "std_msgs/msg/Float64MultiArray",
    "/end_effector_states": "geometry_msgs/msg/PoseStamped",
    "/reference/task_states": "geometry_msgs/msg/PoseStamped",
    "/hasReached": "std_msgs/msg/Bool",
    "/scheduler/state": "std_msgs/msg/String",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/ink": "visualization_msgs/msg/MarkerArray",
}


@pytest.fixture(scope="module")
def drawn(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, list[tuple[int, Any]]], int]:
    """``fibo-qp draw I --bag``: the bag's messages per topic as (log time [ns], decoded), and the plan's moves."""
    tmp = tmp_path_factory.mktemp("bag")
    assert main(["draw", "I", "--ik", "analytic", "--out", str(tmp / "out"), "--bag", str(tmp / "bag")]) == 0
    assert main(["plan", "I", "--out", str(tmp / "plan.yaml")]) == 0
    moves = len(yaml.safe_load((tmp / "plan.yaml").read_text())["moves"])
    meta = yaml.safe_load((tmp / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["storage_identifier"] == "mcap" and meta["version"] == 8
    assert meta["custom_data"] == {"fibo_qp.robot": "lab_arm", "fibo_qp.text": "I"}
    files = sorted((tmp / "bag").iterdir())
    assert [f.name for f in files if f.suffix == ".mcap"] == ["bag.mcap"] and (tmp / "bag" / "metadata.yaml").is_file()
    messages: dict[str, list[tuple[int, Any]]] = defaultdict(list)
    with (tmp / "bag" / "bag.mcap").open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None
        assert {s.name: s.encoding for s in summary.schemas.values()} == {t: "ros2msg" for t in TOPICS.values()}
        channels = {c.topic: (summary.schemas[c.schema_id].name, c.message_encoding) for c in summary.channels.values()}
        assert channels == {topic: (kind, "cdr") for topic, kind in TOPICS.items()}
        for _, channel, message, decoded in reader.iter_decoded_messages():
            messages[channel.topic].append((message.log_time, decoded))
    return tmp, messages, moves


def _ns(t: float) -> int:
    return round(t * 1e9)


def _stamp(msg: Any) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def test_per_tick_topics_equal_the_trace(drawn: tuple[Path, dict[str, list[tuple[int, Any]]], int]) -> None:
    tmp, messages, _ = drawn
    tr = read_trace(tmp / "out" / "trace.csv")
    ticks = [_ns(t) for t in tr.t]
    columns = {
        "/joint_states": (tr.q, tr.dq),
        "/reference/joint_states": (tr.q_ref, tr.dq_ref),
    }
    for topic, (pos, vel) in columns.items():
        msgs = messages[topic]
        assert [t for t, _ in msgs] == ticks and [_stamp(m) for _, m in msgs] == ticks
        assert all(list(m.name) == tr.joint_names for _, m in msgs)
        np.testing.assert_array_equal(np.array([m.position for _, m in msgs]), pos)  # exact: repr round trip
        np.testing.assert_array_equal(np.array([m.velocity for _, m in msgs]), vel)
    effort = np.array([m.effort for _, m in messages["/joint_states"]])
    assert effort.shape == tr.q.shape and np.all(np.isfinite(effort))
    assert np.abs(effort[:, 1]).max() > 0.05  # joint_2 holds the arm against gravity [N·m]
    assert all(len(m.effort) == 0 for _, m in messages["/reference/joint_states"])
    cmd = messages["/joint_velocity_controller/commands"]
    assert [t for t, _ in cmd] == ticks
    np.testing.assert_array_equal(np.array([m.data for _, m in cmd]), tr.dq_cmd)
    for topic, p in (("/end_effector_states", tr.p), ("/reference/task_states", tr.p_ref)):
        msgs = messages[topic]
        assert [t for t, _ in msgs] == ticks and all(m.header.frame_id == "world" for _, m in msgs)
        xyz = np.array([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for _, m in msgs])
        np.testing.assert_array_equal(xyz, p)


def test_events_scheduler_state_and_reached(drawn: tuple[Path, dict[str, list[tuple[int, Any]]], int]) -> None:
    tmp, messages, moves = drawn
    tr = read_trace(tmp / "out" / "trace.csv")
    change = [i for i in range(len(tr.t)) if i == 0 or tr.state[i] != tr.state[i - 1]]
    states = messages["/scheduler/state"]
    assert [t for t, _ in states] == [_ns(tr.t[i]) for i in change]
    assert [m.data for _, m in states] == [str(tr.state[i]) for i in change]
    reached = messages["/hasReached"]
    assert len(reached) == moves and all(m.data is True for _, m in reached)
    times = {t for t, _ in reached}
    assert {_ns(tr.t[i]) for i in change[1:]} <= times  # every state change after the first is a reached event
    assert max(times) == _ns(tr.t[np.flatnonzero(tr.state == "DONE")[0]])


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate v by the unit quaternion q = (x, y, z, w)."""
    u, w = q[:3], q[3]
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def _compose(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    (ta, qa), (tb, qb) = a, b
    x1, y1, z1, w1 = qa
    x2, y2, z2, w2 = qb
    q = np.array(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ]
    )
    return ta + _rotate(qa, tb), q


def _pen_from_tf(msg: Any) -> np.ndarray:
    """The pen tip in the world, composing the message's transforms from ``world`` down to ``pen_tip``."""
    edges = {}
    for tf in msg.transforms:
        t, r = tf.transform.translation, tf.transform.rotation
        edges[tf.child_frame_id] = (tf.header.frame_id, (np.array([t.x, t.y, t.z]), np.array([r.x, r.y, r.z, r.w])))
    chain, frame = [], "pen_tip"
    while frame != "world":
        parent, tf_ = edges[frame]
        chain.append(tf_)
        frame = parent
    pose = (np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
    for tf_ in reversed(chain):
        pose = _compose(pose, tf_)
    return pose[0]


def test_tf_carries_every_body_at_50_hz(drawn: tuple[Path, dict[str, list[tuple[int, Any]]], int]) -> None:
    tmp, messages, _ = drawn
    tr = read_trace(tmp / "out" / "trace.csv")
    tfs = messages["/tf"]
    times = np.array([t for t, _ in tfs]) * 1e-9
    assert times[0] == 0.0 and times[-1] == pytest.approx(tr.t[-1], abs=1e-9)
    assert np.diff(times).max() <= 1.0 / 50.0 + 1e-9
    for _, msg in tfs:
        assert {t.child_frame_id for t in msg.transforms} == {"base", "link_1", "link_2", "link_3", "pen_tip"}
    index = {_ns(t): i for i, t in enumerate(tr.t)}
    worst = max(float(np.linalg.norm(_pen_from_tf(m) - tr.p[index[t]])) for t, m in tfs)
    assert worst < 1e-9  # the chain of body frames at the measured q puts the pen where the trace has it [m]


def _ink_mask(tr: Trace, canvas: Canvas) -> np.ndarray:
    return np.abs((tr.p - canvas.origin) @ canvas.normal) <= INK_DISTANCE


def test_ink_markers(drawn: tuple[Path, dict[str, list[tuple[int, Any]]], int]) -> None:
    tmp, messages, _ = drawn
    tr = read_trace(tmp / "out" / "trace.csv")
    canvas = Strokes.read(tmp / "out" / "strokes.json").canvas
    ink = messages["/ink"]
    times = np.array([t for t, _ in ink]) * 1e-9
    assert np.diff(times).max() <= 0.1 + 1e-9 and times[-1] == pytest.approx(tr.t[-1], abs=1e-9)
    inked = {tuple(p) for p in tr.p[_ink_mask(tr, canvas)]}
    last = ink[-1][1].markers
    assert len(last) >= 1 and all(m.type == 4 and m.header.frame_id == "world" and m.ns == "ink" for m in last)
    points = [(p.x, p.y, p.z) for m in last for p in m.points]
    assert all(p in inked for p in points)  # every point is a tick of the trace where the pen left ink
    # Marks only grow: each message's points are a prefix-wise subset of the last one's.
    counts = [sum(len(m.points) for m in msg.markers) for _, msg in ink]
    assert counts == sorted(counts) and counts[-1] == len(points) >= 20


def test_rosbags_reader_agrees(drawn: tuple[Path, dict[str, list[tuple[int, Any]]], int]) -> None:
    from rosbags.highlevel import AnyReader

    tmp, messages, _ = drawn
    with AnyReader([tmp / "bag"]) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == TOPICS
        assert {c.topic: c.msgcount for c in reader.connections} == {t: len(m) for t, m in messages.items()}
        conn = next(c for c in reader.connections if c.topic == "/joint_states")
        _, stamp, raw = next(reader.messages(connections=[conn]))
        first = reader.deserialize(raw, conn.msgtype)
    np.testing.assert_array_equal(first.position, messages["/joint_states"][0][1].position)
    assert stamp == 0


def test_bag_into_a_folder_that_is_not_a_bag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "notes"
    folder.mkdir()
    (folder / "keep.txt").write_text("mine\n")
    assert main(["draw", "I", "--out", str(tmp_path / "out"), "--bag", str(folder)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("fibo-qp: error: --bag ") and "not a rosbag2 bag" in err
    assert not (tmp_path / "out").exists() and [f.name for f in folder.iterdir()] == ["keep.txt"]


def test_bag_must_not_hold_the_outputs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert main(["draw", "I", "--out", str(out / "out"), "--bag", str(out)]) == 2
    assert "holds the --out folder" in capsys.readouterr().err and not out.exists()
