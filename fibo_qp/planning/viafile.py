"""Via-point files: the plan that ``fibo-qp draw`` executes, written out (``fibo-qp plan``) and read back
(``fibo-qp run``), as the lab's scheduler reads its list of via points from a YAML data file.

Format (``docs/via-points.md`` has a full example)::

    format: fibo_qp/via-points/1
    text: FI                      # what the plan draws (informational)
    robot: lab_arm                # the model folder it was planned for: run uses it (a different --robot is an error)
    start: [0.1503, 0.0, 0.0804]  # the pen at the robot's home [m, world]: the plan starts and ends there
    moves:
      - kind: travel              # travel | lower | draw | raise | home
        mode: linear              # the pen moves in task space (the only mode)
        to: [0.19, -0.065, 0.01]  # the via point the move ends at [m, world]
        pen_down: false           # true exactly for kind draw
        duration: 1.0416          # [s]; optional: a move without one is timed from the limits
      - kind: draw
        letter: F                 # optional: the letter and stroke it draws (trace columns letter, stroke)
        stroke: 0
        path:                     # optional: the pieces from the previous via point to `to`, drawn as one move:
          - [0.19, -0.045, 0.0]   #   a point is a straight line to it,
          - {arc: {via: [0.17, -0.04, 0.0], to: [0.15, -0.045, 0.0]}}   # or a circular arc through via
        to: [0.15, -0.045, 0.0]
        pen_down: true
        duration: 0.9

A move without ``path`` is a straight line from the previous via point to ``to``. Durations are honoured when the
joints' limits allow them and lengthened (the report lists those moves) when they do not.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fibo_qp.config import LARGEST
from fibo_qp.errors import ConfigError
from fibo_qp.paths.chain import PathChain
from fibo_qp.paths.segments import Arc, Line, Segment
from fibo_qp.planning.plan import KINDS, MoveSpec, TimedMove
from fibo_qp.strokes import Stroke

FORMAT = "fibo_qp/via-points/1"
MOVE_KEYS = {"kind", "mode", "to", "pen_down", "duration", "letter", "stroke", "path"}


def _floats(x: np.ndarray) -> list[float]:
    """A point for a message, to the nanometre."""
    return [float(round(v, 9)) for v in x]


def _exact(x: np.ndarray) -> list[float]:
    """A point for the file, every float to the last bit (YAML writes the shortest text that reads back the same):
    rounded, even to 1e-12 m, one hop of ``fibo-qp plan FI`` was timed 1.3 µs longer by ``run`` than by ``draw``
    (the sampled timing is not continuous in the path at that scale), and ``run`` no longer reproduced ``draw``."""
    return [float(v) for v in x]


def segments_of(move: MoveSpec) -> list[Segment]:
    """The lines and arcs of a move's path."""
    seg = move.segment
    if isinstance(seg, PathChain):
        return list(seg.segments)
    assert isinstance(seg, (Line, Arc)), f"unexpected path {type(seg).__name__}"
    return [seg]


def plan_document(moves: list[Any], text: str, robot: str, start: np.ndarray) -> dict[str, Any]:
    """The via-point document of a timed plan.

    The turns of an arm that holds its pen along the normal (from and back to home, :mod:`fibo_qp.planning.turn`)
    are not written: ``fibo-qp run`` adds them as ``draw`` does.
    """
    out = []
    for tm in moves:
        if not isinstance(tm, TimedMove):  # a turn of the pen axis: run adds its own
            continue
        m = tm.move
        entry: dict[str, Any] = {"kind": m.kind, "mode": "linear"}
        if m.letter:
            entry["letter"], entry["stroke"] = m.letter, int(m.stroke)
        segs = segments_of(m)
        if len(segs) > 1 or isinstance(segs[0], Arc):
            path: list[Any] = []
            for seg in segs:
                if isinstance(seg, Arc):
                    path.append({"arc": {"via": _exact(seg.via), "to": _exact(seg.end)}})
                else:
                    path.append(_exact(seg.end))
            entry["path"] = path
        entry["to"] = _exact(m.end)
        entry["pen_down"] = m.pen_down
        entry["duration"] = float(round(tm.duration, 9))  # to 1 ns: readable, and within what the timing resolves
        out.append(entry)
    return {"format": FORMAT, "text": text, "robot": robot, "start": _exact(start), "moves": out}


class _FlowLists(yaml.SafeDumper):
    """Write lists of numbers on one line, everything else in block style."""


def _represent_list(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
    flow = all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_FlowLists.add_representer(list, _represent_list)


def write_plan(path: Path, document: dict[str, Any]) -> None:
    """Write a via-point document as YAML, with a header comment."""
    header = (
        "# fibo_qp via points: the moves `fibo-qp draw` executes, in order. Edit and run with `fibo-qp run FILE`.\n"
        "# Points in world coordinates [m], durations [s] (optional: a move without one is timed from the limits).\n"
    )
    body = yaml.dump(document, Dumper=_FlowLists, sort_keys=False, width=120)
    Path(path).write_text(header + body)


def _point(value: Any, where: str) -> np.ndarray:
    ok = isinstance(value, list) and len(value) == 3
    ok = ok and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value)
    if not ok:
        raise ConfigError(f"{where} = {value!r}: must be a point [x, y, z] in metres")
    p = np.array(value, dtype=float)
    if not np.all(np.isfinite(p)):
        raise ConfigError(f"{where} = {value!r}: must be finite (no NaN or inf)")
    if np.abs(p).max() > LARGEST:
        raise ConfigError(f"{where} = {value!r}: too far; a point lies within {LARGEST:g} m of the world origin")
    return p


def _piece(entry: Any, here: np.ndarray, where: str) -> Segment:
    if isinstance(entry, dict):
        arc = entry.get("arc") if set(entry) == {"arc"} else None
        if not isinstance(arc, dict) or set(arc) != {"via", "to"}:
            raise ConfigError(f"{where} = {entry!r}: an arc is written {{arc: {{via: [x, y, z], to: [x, y, z]}}}}")
        via, to = _point(arc["via"], f"{where}.arc.via"), _point(arc["to"], f"{where}.arc.to")
        try:
            return Arc(here, via, to)
        except ValueError:
            raise ConfigError(
                f"{where}: arc from {_floats(here)} via {_floats(via)} to {_floats(to)} has no unique circle: move "
                "via off the line through its ends"
            ) from None
    to = _point(entry, where)
    if np.linalg.norm(to - here) < 1e-9:
        raise ConfigError(f"{where} = {entry!r}: repeats the previous point; remove it")
    return Line(here, to)


def plan_robot(path: Path) -> str | None:
    """The robot a via-point file names (its ``robot`` key), or None when it names none.

    Raises:
        ConfigError: The file cannot be read, or its ``robot`` is not the name of a model folder.
    """
    from fibo_qp.config import read_yaml
    from fibo_qp.robot import available_robots

    robot = read_yaml(path).get("robot")
    if robot is None:
        return None
    robots = available_robots()
    if not isinstance(robot, str) or robot not in robots:
        raise ConfigError(f"{path}: robot = {robot!r}: not a model folder under models/; one of {', '.join(robots)}")
    return robot


def read_plan(path: Path, start: np.ndarray) -> tuple[str, list[MoveSpec]]:
    """Read a via-point file into moves that start at ``start`` (the robot's home pen position).

    Returns:
        The file's ``text`` (or its name) and the moves, with their requested durations.

    Raises:
        ConfigError: The file is not a via-point file, or a move is malformed; one line naming the file, the move,
            the key and the fix.
    """
    from fibo_qp.config import read_yaml

    doc = read_yaml(path)
    src = str(path)
    unknown = set(doc) - {"format", "text", "robot", "start", "moves"}
    if unknown:
        raise ConfigError(
            f"{src}: unknown key '{sorted(unknown)[0]}'; a via-point file has format, text, robot, start, moves"
        )
    if doc.get("format", FORMAT) != FORMAT:
        raise ConfigError(f"{src}: format = {doc.get('format')!r}: expected {FORMAT!r}")
    moves_in = doc.get("moves")
    if not isinstance(moves_in, list) or not moves_in:
        raise ConfigError(f"{src}: 'moves' must be a non-empty list of moves (see docs/via-points.md)")
    here = np.asarray(start, dtype=float)
    moves: list[MoveSpec] = []
    for i, entry in enumerate(moves_in):
        where = f"{src}: moves[{i}]"
        if not isinstance(entry, dict):
            raise ConfigError(f"{where} = {entry!r}: a move is a mapping with kind, to, ...")
        bad = set(entry) - MOVE_KEYS
        if bad:
            raise ConfigError(f"{where}: unknown key '{sorted(bad)[0]}'; allowed: {', '.join(sorted(MOVE_KEYS))}")
        for key in ("kind", "to"):
            if key not in entry:
                raise ConfigError(f"{where}: missing key '{key}'")
        kind = entry["kind"]
        if kind not in KINDS:
            raise ConfigError(f"{where}.kind = {kind!r}: choose one of {', '.join(KINDS)}")
        if entry.get("mode", "linear") != "linear":
            raise ConfigError(f"{where}.mode = {entry['mode']!r}: only 'linear' moves are supported")
        pen_down = entry.get("pen_down", kind == "draw")
        if pen_down is not (kind == "draw"):
            raise ConfigError(f"{where}.pen_down = {pen_down!r}: the pen is down exactly on draw moves")
        to = _point(entry["to"], f"{where}.to")
        pieces = entry.get("path", [entry["to"]])
        if not isinstance(pieces, list) or not pieces:
            raise ConfigError(f"{where}.path: must be a non-empty list of points and arcs")
        segs: list[Segment] = []
        p = here
        for j, piece in enumerate(pieces):
            segs.append(_piece(piece, p, f"{where}.path[{j}]"))
            p = segs[-1].point(1.0)
        if np.linalg.norm(p - to) > 1e-6:
            raise ConfigError(f"{where}: its path ends at {_floats(p)}, not at to = {_floats(to)}")
        duration = entry.get("duration")
        if duration is not None:
            ok = isinstance(duration, (int, float)) and not isinstance(duration, bool)
            if not ok or not math.isfinite(duration) or duration <= 0:
                raise ConfigError(f"{where}.duration = {duration!r}: must be a number of seconds > 0 (or omitted)")
        letter = entry.get("letter", "")
        stroke = entry.get("stroke", -1)
        if not isinstance(letter, str) or not isinstance(stroke, int) or isinstance(stroke, bool):
            raise ConfigError(f"{where}: letter must be a string and stroke a whole number")
        segment = segs[0] if len(segs) == 1 else PathChain(segs)
        requested = None if duration is None else float(duration)
        moves.append(MoveSpec(kind, segment, letter, stroke, requested, index=i))
        here = p
    # Draw moves without a letter: consecutive ones are one stroke, numbered in order.
    group, prev_draw = -1, False
    for m in moves:
        if m.kind == "draw" and not m.letter:
            group += 0 if prev_draw else 1
            m.stroke = group
        prev_draw = m.kind == "draw"
    return str(doc.get("text", Path(path).stem)), moves


def strokes_of(moves: list[MoveSpec]) -> list[Stroke]:
    """The pen-down strokes of a plan: consecutive draw moves of one letter and stroke make one stroke."""
    strokes: list[Stroke] = []
    prev: MoveSpec | None = None
    for m in moves:
        if m.kind != "draw":
            prev = m
            continue
        same = prev is not None and prev.kind == "draw" and (prev.letter, prev.stroke) == (m.letter, m.stroke)
        if same and strokes:
            strokes[-1].segments.extend(segments_of(m))
        else:
            strokes.append(Stroke(m.letter, m.stroke, segments_of(m)))
        prev = m
    return strokes
