# H: left stem, bar, right stem
name: "H"
advance: 0.75
strokes:
  - [[0, 1], [0, 0]]
  - [[0, 0.52], [0.7, 0.52]]
  - [[0.7, 1], [0.7, 0]]
