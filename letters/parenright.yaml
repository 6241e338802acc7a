# ): the mirror image of (
name: ")"
advance: 0.35
strokes:
  - [[0, 1],
     {arc: {via: [0.3, 0.45], to: [0, -0.1]}}]
