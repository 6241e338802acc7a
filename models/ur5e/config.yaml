# Defaults that fit the UR5e-like arm, merged over fibo_qp/defaults.yaml and under the user's --config.
canvas:
  origin: [0.49, 0.06, 0.0]   # a table at the base's height, under the home pose's pen
  u: [0.0, 1.0, 0.0]
  normal: [0.0, 0.0, 1.0]
  letter_height: 0.04
tracker:
  kp: 60.0                    # [1/s] with ki = kp²/4: critically damped error dynamics, ωn = 30 rad/s
  ki: 900.0                   # [1/s²]
ik:
  orientation_cost: 0.0       # the pen's roll about its axis stays free
  axis_cost: 1.0              # keeps the pen's axis along the canvas normal, into the canvas [cost/rad]
