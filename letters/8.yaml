# 8: the lower circle (counter-clockwise) from the waist, then the upper one (clockwise):
# one smooth stroke
name: "8"
advance: 0.65
strokes:
  - [[0.3, 0.54],
     {arc: {via: [0.0662, 0.405], to: [0.0662, 0.135]}},
     {arc: {via: [0.3, 0], to: [0.5338, 0.135]}},
     {arc: {via: [0.5338, 0.405], to: [0.3, 0.54]}},
     {arc: {via: [0.1008, 0.655], to: [0.1008, 0.885]}},
     {arc: {via: [0.3, 1], to: [0.4992, 0.885]}},
     {arc: {via: [0.4992, 0.655], to: [0.3, 0.54]}}]
