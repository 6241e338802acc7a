# 3: the upper bowl (clockwise) to the middle, then the larger lower bowl (clockwise)
name: "3"
advance: 0.65
strokes:
  - [[0.0825, 0.8614],
     {arc: {via: [0.2843, 0.9995], to: [0.5024, 0.889]}},
     {arc: {via: [0.5104, 0.6446], to: [0.3, 0.52]}},
     {arc: {via: [0.5279, 0.3851], to: [0.5193, 0.1203]}},
     {arc: {via: [0.283, 0.0006], to: [0.0644, 0.1501]}}]
