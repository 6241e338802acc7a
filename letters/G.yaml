# G: the circle of O from the upper right, round past the bottom to the right side, then the bar in
name: "G"
advance: 1.05
strokes:
  - [[0.8, 0.9], {arc: {via: [0, 0.5], to: [1, 0.5]}}, [0.58, 0.5]]
