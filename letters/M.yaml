# M: one stroke: up, down to the baseline, up, down
name: "M"
advance: 0.85
strokes:
  - [[0, 0], [0, 1], [0.4, 0], [0.8, 1], [0.8, 0]]
