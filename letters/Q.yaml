# Q: the circle of O and a tail across its lower right
name: "Q"
advance: 1.05
strokes:
  - [[0.5, 1], {arc: {via: [0, 0.5], to: [0.5, 0]}}, {arc: {via: [1, 0.5], to: [0.5, 1]}}]
  - [[0.62, 0.28], [1, -0.06]]
