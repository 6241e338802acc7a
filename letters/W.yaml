# W: one stroke
name: "W"
advance: 0.99
strokes:
  - [[0, 1], [0.22, 0], [0.47, 1], [0.72, 0], [0.94, 1]]
