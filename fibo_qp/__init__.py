"""fibo_qp: a simulated arm writes text on a plane.

The lab's trajectory-tracking chain — scheduler, generator (Ruckig), inverse kinematics (analytic or a QP on mink),
PI tracker and proximity detector — on a velocity-controlled MuJoCo arm.
"""

__version__ = "0.1.0"
