"""``--bag DIR``: the run as a ROS 2 bag (rosbag2 folder: ``metadata.yaml`` and one MCAP file), at simulated time.

The messages are CDR-encoded by ``rosbags`` (its ROS 2 Humble type store; the MCAP file carries each type's
``ros2msg`` schema, in zstd-compressed chunks as MCAP allows), so that ``ros2 bag play DIR`` replays the run and
Foxglove opens it. Topics (the lab's names, ``docs/rosbag.md``), one message per control tick unless said,
stamped and logged at the tick's time ``t``:

| topic | type | values (``trace.csv`` columns) |
|---|---|---|
| ``/joint_states`` | sensor_msgs/msg/JointState | ``q_<j>``, ``dq_<j>``, effort (actuator forces [N·m]) |
| ``/reference/joint_states`` | sensor_msgs/msg/JointState | ``q_ref_<j>``, ``dq_ref_<j>`` (no effort) |
| ``/joint_velocity_controller/commands`` | std_msgs/msg/Float64MultiArray | ``dq_cmd_<j>`` |
| ``/end_effector_states`` | geometry_msgs/msg/PoseStamped | ``px, py, pz`` (orientation: identity) |
| ``/reference/task_states`` | geometry_msgs/msg/PoseStamped | ``px_ref, py_ref, pz_ref`` (identity) |
| ``/hasReached`` | std_msgs/msg/Bool | ``true`` at each reached event (a move's end) |
| ``/scheduler/state`` | std_msgs/msg/String | ``state``, at the first tick and at each change |
| ``/tf`` | tf2_msgs/msg/TFMessage | every body of the arm and ``pen_tip``, at :data:`TF_RATE` |
| ``/ink`` | visualization_msgs/msg/MarkerArray | the ink so far, one LINE_STRIP per mark, at :data:`INK_RATE` |
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from fibo_qp.errors import ConfigError
from fibo_qp.record.bag_frames import BodyFrames, ink_strips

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
TF_RATE = 50.0
"""Least rate of ``/tf`` [Hz]: every ⌊control_rate / TF_RATE⌋-th tick, and the last."""
INK_RATE = 10.0
"""Least rate of ``/ink`` [Hz]."""
INK_WIDTH = 0.001
"""Line width of the ink markers [m]."""
FRAME = "world"


def check_bag_target(path: Path, out_dir: Path | None = None) -> None:
    """Fail early (before simulating) when ``--bag DIR`` cannot be written.

    Raises:
        ConfigError: DIR is a file, a folder that is not empty and not a rosbag2 folder, not writable, or the
            ``--out`` folder or one that holds it (writing the bag would replace the outputs).
    """
    if out_dir is not None:
        bag, out = path.resolve(), out_dir.resolve()
        if bag == out or bag in out.parents:
            raise ConfigError(f"--bag {path}: holds the --out folder {out_dir}; give the bag a folder of its own")
    if path.exists():
        if not path.is_dir():
            raise ConfigError(f"--bag {path}: is a file; give the path of a folder to create")
        if any(path.iterdir()) and not (path / "metadata.yaml").is_file():
            raise ConfigError(f"--bag {path}: a folder that is not a rosbag2 bag; give a new or an empty folder")
    parent = path.resolve().parent
    while not parent.exists():
        parent = parent.parent
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ConfigError(f"--bag {path}: cannot write in {parent}; choose a writable folder")


def _reached_times(result: Any) -> list[float]:
    """Times [s] of the proximity detector's reached events: each move's end, but a fault's."""
    ends = [t1 for *_, t1 in result.move_times]
    if result.final_state.name == "FAULT" and ends:
        ends = ends[:-1]
    return ends


class _Messages:
    """Builds the messages of one tick from the trace (rosbags' Humble types)."""

    def __init__(self, typestore: Any, joint_names: list[str]):
        self.ts = typestore
        self.T = typestore.types
        self.names = list(joint_names)

    def header(self, t: float, frame: str = "") -> Any:
        ns = round(t * 1e9)
        stamp = self.T["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
        return self.T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    def joint_state(self, t: float, q: np.ndarray, dq: np.ndarray, effort: np.ndarray | None) -> Any:
        return self.T["sensor_msgs/msg/JointState"](
            header=self.header(t),
            name=self.names,
            position=np.ascontiguousarray(q, dtype=np.float64),
            velocity=np.ascontiguousarray(dq, dtype=np.float64),
            effort=np.ascontiguousarray(effort if effort is not None else [], dtype=np.float64),
        )

    def array(self, values: np.ndarray) -> Any:
        layout = self.T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
        return self.T["std_msgs/msg/Float64MultiArray"](
            layout=layout, data=np.ascontiguousarray(values, dtype=np.float64)
        )

    def pose(self, t: float, p: np.ndarray) -> Any:
        g = "geometry_msgs/msg/"
        pose = self.T[g + "Pose"](
            position=self.T[g + "Point"](x=float(p[0]), y=float(p[1]), z=float(p[2])),
            orientation=self.T[g + "Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        )
        return self.T[g + "PoseStamped"](header=self.header(t, FRAME), pose=pose)

    def tf(self, t: float, frames: BodyFrames, q: np.ndarray) -> Any:
        g = "geometry_msgs/msg/"
        pos, quat = frames.transforms(q)
        out = []
        for child, parent, x, r in zip(frames.names, frames.parents, pos, quat, strict=True):
            tr = self.T[g + "Transform"](
                translation=self.T[g + "Vector3"](x=float(x[0]), y=float(x[1]), z=float(x[2])),
                rotation=self.T[g + "Quaternion"](x=float(r[1]), y=float(r[2]), z=float(r[3]), w=float(r[0])),
            )
            stamped = self.T[g + "TransformStamped"]
            out.append(stamped(header=self.header(t, parent), child_frame_id=child, transform=tr))
        return self.T["tf2_msgs/msg/TFMessage"](transforms=out)

    def ink(self, t: float, p: np.ndarray, strips: list[np.ndarray], upto: int) -> Any:
        """The marks made up to tick ``upto`` (the mark being drawn up to the pen's point there), one LINE_STRIP each
        (marks of one point left out)."""
        T, g = self.T, "geometry_msgs/msg/"
        markers = []
        for k, ticks in enumerate(strips):
            sel = ticks[ticks <= upto]
            if len(sel) and ticks[-1] > upto and sel[-1] != upto:
                sel = np.append(sel, upto)  # the mark being drawn, up to the pen
            if len(sel) < 2:
                continue
            points = [T[g + "Point"](x=float(x), y=float(y), z=float(z)) for x, y, z in p[sel]]
            marker = T["visualization_msgs/msg/Marker"](
                header=self.header(t, FRAME),
                ns="ink",
                id=k,
                type=4,  # LINE_STRIP
                action=0,  # ADD
                pose=T[g + "Pose"](
                    position=T[g + "Point"](x=0.0, y=0.0, z=0.0),
                    orientation=T[g + "Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                ),
                scale=T[g + "Vector3"](x=INK_WIDTH, y=0.0, z=0.0),
                color=T["std_msgs/msg/ColorRGBA"](r=0.08, g=0.19, b=0.48, a=1.0),
                lifetime=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0),
                frame_locked=False,
                points=points,
                colors=[],
                texture_resource="",
                texture=T["sensor_msgs/msg/CompressedImage"](
                    header=self.header(t), format="", data=np.zeros(0, dtype=np.uint8)
                ),
                uv_coordinates=[],
                text="",
                mesh_resource="",
                mesh_file=T["visualization_msgs/msg/MeshFile"](filename="", data=np.zeros(0, dtype=np.uint8)),
                mesh_use_embedded_materials=False,
            )
            markers.append(marker)
        return T["visualization_msgs/msg/MarkerArray"](markers=markers)


def write_bag(path: Path, job: Any, result: Any) -> Path:
    """Write the run's bag into a new temporary folder beside ``path``; returns the bag folder written there.

    :func:`move_bag_into_place` then moves it to ``path`` (so that a failure leaves no half-written bag).
    """
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    path = Path(path).resolve()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    bag = tmp / path.name
    try:
        ts = get_typestore(Stores.ROS2_HUMBLE)
        tr = result.trace
        msgs = _Messages(ts, tr.joint_names)
        frames = BodyFrames(job.robot)
        strips = ink_strips(tr, job.canvas)
        rate = float(job.config["sim"]["control_rate"])
        tf_every = max(1, math.floor(rate / TF_RATE + 1e-9))
        ink_every = max(1, math.floor(rate / INK_RATE + 1e-9))
        reached = {round(t * 1e9) for t in _reached_times(result)}
        last = len(tr.t) - 1
        writer = Writer(bag, version=8, storage_plugin=StoragePlugin.MCAP)
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)  # MCAP's own zstd chunks
        with writer:
            writer.set_custom_data("fibo_qp.robot", str(job.robot.name))  # metadata.yaml's custom_data
            writer.set_custom_data("fibo_qp.text", str(job.text))
            conn = {topic: writer.add_connection(topic, kind, typestore=ts) for topic, kind in TOPICS.items()}

            def put(topic: str, ns: int, msg: Any) -> None:
                writer.write(conn[topic], ns, ts.serialize_cdr(msg, TOPICS[topic]))

            String, Bool = ts.types["std_msgs/msg/String"], ts.types["std_msgs/msg/Bool"]
            for i, t in enumerate(tr.t.tolist()):
                ns = round(t * 1e9)
                effort = tr.effort[i] if tr.effort is not None else None
                if i == 0 or tr.state[i] != tr.state[i - 1]:
                    put("/scheduler/state", ns, String(data=str(tr.state[i])))
                if ns in reached:
                    put("/hasReached", ns, Bool(data=True))
                put("/joint_states", ns, msgs.joint_state(t, tr.q[i], tr.dq[i], effort))
                put("/reference/joint_states", ns, msgs.joint_state(t, tr.q_ref[i], tr.dq_ref[i], None))
                put("/joint_velocity_controller/commands", ns, msgs.array(tr.dq_cmd[i]))
                put("/end_effector_states", ns, msgs.pose(t, tr.p[i]))
                put("/reference/task_states", ns, msgs.pose(t, tr.p_ref[i]))
                if i % tf_every == 0 or i == last:
                    put("/tf", ns, msgs.tf(t, frames, tr.q[i]))
                if i % ink_every == 0 or i == last:
                    put("/ink", ns, msgs.ink(t, tr.p, strips, i))
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return bag


def move_bag_into_place(bag: Path, path: Path) -> None:
    """Move a bag written by :func:`write_bag` to ``path`` (replacing a bag there) and remove its temporary folder."""
    path = Path(path).resolve()
    try:
        if path.exists():
            shutil.rmtree(path)
        os.replace(bag, path)
    finally:
        shutil.rmtree(bag.parent, ignore_errors=True)


def discard_bag(bag: Path) -> None:
    """Remove a bag written by :func:`write_bag` that will not be used."""
    shutil.rmtree(bag.parent, ignore_errors=True)


def save_bag(path: Path, job: Any, result: Any) -> Path:
    """Write the bag of a run into ``path`` at once (what ``--bag`` does); returns the folder.

    Example::

        drawing = fibo_qp.draw("FI")
        save_bag(Path("out/fi_bag"), drawing.job, drawing.result)

    Raises:
        ConfigError: ``path`` cannot hold a bag (see :func:`check_bag_target`).
    """
    path = Path(path)
    check_bag_target(path)
    move_bag_into_place(write_bag(path, job, result), path)
    return path
