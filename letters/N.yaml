# N: one stroke: up, diagonal, up
name: "N"
advance: 0.75
strokes:
  - [[0, 0], [0, 1], [0.7, 0], [0.7, 1]]
