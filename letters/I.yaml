# I: a single stem, centred in a narrow advance
name: "I"
advance: 0.15
strokes:
  - [[0.05, 1], [0.05, 0]]
