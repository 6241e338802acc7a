# P: stem, top bar, a half-circle bowl, back to the stem
name: "P"
advance: 0.67
strokes:
  - [[0, 0], [0, 1], [0.35, 1], {arc: {via: [0.62, 0.73], to: [0.35, 0.46]}}, [0, 0.46]]
