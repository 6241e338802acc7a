# X: two diagonals
name: "X"
advance: 0.7
strokes:
  - [[0, 1], [0.65, 0]]
  - [[0.65, 1], [0, 0]]
