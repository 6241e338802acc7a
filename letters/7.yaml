# 7: the top bar and the diagonal
name: "7"
advance: 0.65
strokes:
  - [[0, 1],
     [0.6, 1],
     [0.2, 0]]
