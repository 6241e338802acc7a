# (: one arc from above the cap height to below the baseline
name: "("
advance: 0.35
strokes:
  - [[0.3, 1],
     {arc: {via: [0, 0.45], to: [0.3, -0.1]}}]
