# ': a short tick at the cap height
name: "'"
advance: 0.1
strokes:
  - [[0.05, 1],
     [0.05, 0.72]]
