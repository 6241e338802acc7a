# Defaults that fit the lab arm, merged over fibo_qp/defaults.yaml and under the user's --config.
canvas:
  origin: [0.19, -0.065, 0.0]
  u: [0.0, 1.0, 0.0]
  normal: [0.0, 0.0, 1.0]
  letter_height: 0.04
