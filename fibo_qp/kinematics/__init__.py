"""The lab's kinematics server: forward (MuJoCo) and inverse (analytic or QP) kinematics."""

from fibo_qp.kinematics.analytic import AnalyticKinematics, IVKResult
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.kinematics.server import KinematicsServer

__all__ = ["AnalyticKinematics", "ForwardKinematics", "IVKResult", "KinematicsServer"]
