# 4: the stem down from the top, the diagonal, the bar
name: "4"
advance: 0.65
strokes:
  - [[0.45, 0],
     [0.45, 1],
     [0, 0.3],
     [0.62, 0.3]]
