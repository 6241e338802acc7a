# /: one diagonal
name: "/"
advance: 0.55
strokes:
  - [[0, 0],
     [0.5, 1]]
