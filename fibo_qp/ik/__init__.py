"""Differential inverse kinematics as a QP on mink tasks and limits; :func:`solve_ik` is a drop-in ``mink.solve_ik``."""

from fibo_qp.ik.qp_ik import QPInverseKinematics
from fibo_qp.ik.settings import PEN_AXIS, IKSettings
from fibo_qp.ik.solve_ik import IKProblem, solve_ik

__all__ = ["PEN_AXIS", "IKProblem", "IKSettings", "QPInverseKinematics", "solve_ik"]
