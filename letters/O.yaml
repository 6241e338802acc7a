# O: a circle of diameter 1 (the cap height) as two half circles, from the top, counter-clockwise
name: "O"
advance: 1.05
strokes:
  - [[0.5, 1], {arc: {via: [0, 0.5], to: [0.5, 0]}}, {arc: {via: [1, 0.5], to: [0.5, 1]}}]
