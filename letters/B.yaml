# B: stem into the upper bowl; then the middle bar into the (larger) lower bowl, back to the stem:
# line, half circle, line, with the tangent continuous where the bowls meet the bars
name: "B"
advance: 0.72
strokes:
  - [[0, 0], [0, 1], [0.36, 1], {arc: {via: [0.59, 0.77], to: [0.36, 0.54]}}]
  - [[0, 0.54], [0.4, 0.54], {arc: {via: [0.67, 0.27], to: [0.4, 0]}}, [0, 0]]
