"""The pen's paths: lines, circular arcs, and tangent-continuous chains of them."""

from fibo_qp.paths.chain import PathChain, as_path, smooth_runs
from fibo_qp.paths.segments import Arc, Line, Segment, sample

__all__ = ["Arc", "Line", "PathChain", "Segment", "as_path", "sample", "smooth_runs"]
