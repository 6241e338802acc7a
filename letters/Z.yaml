# Z: one stroke
name: "Z"
advance: 0.65
strokes:
  - [[0, 1], [0.6, 1], [0, 0], [0.6, 0]]
