# Defaults that fit the lab arm, merged over fibo_qp/defaults.yaml and under the user's --config.
canvas:
  origin: [0.19, -0.065, 0.0]
  u: [0.0, 1.0, 0.0]
  normal: [0.0, 0.0, 1.0]
  letter_height: 0.04
ik:
  posture_cost: 1.0e-4        # three joints for a 3D pen position: the posture task only regularises, and its pull
                              # toward home biases the QP's reference; at 1e-3 that bias held the pen 0.12 mm off a
                              # point near full stretch (more than scheduler.epsilon), at 1e-4 100 times less
