# V: one stroke
name: "V"
advance: 0.75
strokes:
  - [[0, 1], [0.35, 0], [0.7, 1]]
