# 6: a large arc down the left side, tangent to the loop it turns into (counter-clockwise)
name: "6"
advance: 0.65
strokes:
  - [[0.52, 0.97],
     {arc: {via: [0.1453, 0.7241], to: [0, 0.3]}},
     {arc: {via: [0.15, 0.0402], to: [0.45, 0.0402]}},
     {arc: {via: [0.6, 0.3], to: [0.45, 0.5598]}},
     {arc: {via: [0.15, 0.5598], to: [0, 0.3]}}]
