# 1: the flag, then the stem
name: "1"
advance: 0.45
strokes:
  - [[0.05, 0.78],
     [0.35, 1],
     [0.35, 0]]
