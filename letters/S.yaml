# S: upper terminal, over the top and round the left (two arcs), the spine, round the right
# and along the bottom (two arcs); the two halves are point-symmetric, the tangent continuous
name: "S"
advance: 0.67
strokes:
  - [[0.6222, 0.8643],
     {arc: {via: [0.3971, 0.9942], to: [0.1411, 0.9491]}},
     {arc: {via: [0.0411, 0.7778], to: [0.1377, 0.6047]}},
     [0.4845, 0.3953],
     {arc: {via: [0.5811, 0.2222], to: [0.4811, 0.0509]}},
     {arc: {via: [0.2251, 0.0058], to: [0, 0.1357]}}]
