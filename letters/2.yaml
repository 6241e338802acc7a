# 2: round the top (clockwise) into the diagonal, tangent to it, then the base
name: "2"
advance: 0.65
strokes:
  - [[0.0181, 0.8026],
     {arc: {via: [0.2053, 0.9847], to: [0.4643, 0.951]}},
     {arc: {via: [0.5988, 0.7272], to: [0.5069, 0.4828]}},
     [0, 0],
     [0.6, 0]]
