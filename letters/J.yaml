# J: a stem into a half-circle hook, tangent continuous
name: "J"
advance: 0.55
strokes:
  - [[0.5, 1], [0.5, 0.25], {arc: {via: [0.25, 0], to: [0, 0.25]}}]
