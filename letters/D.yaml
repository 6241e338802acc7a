# D: stem, top bar, a half circle, bottom bar back to the stem, in one stroke
name: "D"
advance: 0.85
strokes:
  - [[0, 0], [0, 1], [0.3, 1], {arc: {via: [0.8, 0.5], to: [0.3, 0]}}, [0, 0]]
