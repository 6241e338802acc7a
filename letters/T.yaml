# T: top bar, then the stem
name: "T"
advance: 0.7
strokes:
  - [[0, 1], [0.65, 1]]
  - [[0.325, 1], [0.325, 0]]
