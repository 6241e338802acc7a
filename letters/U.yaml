# U: down, a half circle round the bottom, up: one smooth stroke
name: "U"
advance: 0.75
strokes:
  - [[0, 1], [0, 0.35], {arc: {via: [0.35, 0], to: [0.7, 0.35]}}, [0.7, 1]]
