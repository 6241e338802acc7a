# 0: an upright oval: two half circles joined by straight sides, tangent continuous,
# from the top, counter-clockwise
name: "0"
advance: 0.65
strokes:
  - [[0.3, 1],
     {arc: {via: [0.0879, 0.9121], to: [0, 0.7]}},
     [0, 0.3],
     {arc: {via: [0.0879, 0.0879], to: [0.3, 0]}},
     {arc: {via: [0.5121, 0.0879], to: [0.6, 0.3]}},
     [0.6, 0.7],
     {arc: {via: [0.5121, 0.9121], to: [0.3, 1]}}]
