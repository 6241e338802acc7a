# The lab arm drawing on a table at its shoulder height (z = 0.135 m), as the lab's via-point files have it.
canvas:
  origin: [0.19, -0.065, 0.135]  # a point of the plane [m]; fibo-qp run takes the plane from it and the normal
  u: [0.0, 1.0, 0.0]
  normal: [0.0, 0.0, 1.0]
