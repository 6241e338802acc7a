# ,: a short tail below the baseline
name: ","
advance: 0.15
strokes:
  - [[0.1, 0.1],
     [0.03, -0.1]]
