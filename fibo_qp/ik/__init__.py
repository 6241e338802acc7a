"""Differential inverse kinematics as a QP on mink tasks and limits."""

from fibo_qp.ik.qp_ik import PEN_AXIS, IKSettings, QPInverseKinematics

__all__ = ["PEN_AXIS", "IKSettings", "QPInverseKinematics"]
