# R: the stroke of P, then the leg from the bowl
name: "R"
advance: 0.67
strokes:
  - [[0, 0], [0, 1], [0.35, 1], {arc: {via: [0.62, 0.73], to: [0.35, 0.46]}}, [0, 0.46]]
  - [[0.35, 0.46], [0.62, 0]]
