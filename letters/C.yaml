# C: the circle of O, open to the right between two points 53° above and below its centre
name: "C"
advance: 0.85
strokes:
  - [[0.8, 0.9], {arc: {via: [0, 0.5], to: [0.8, 0.1]}}]
