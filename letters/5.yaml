# 5: the top bar, the short stem, then the bowl (clockwise)
name: "5"
advance: 0.65
strokes:
  - [[0.56, 1],
     [0.1, 1],
     [0.1492, 0.5649],
     {arc: {via: [0.4684, 0.5412], to: [0.5845, 0.2428]}},
     {arc: {via: [0.3651, 0.0096], to: [0.0602, 0.1072]}}]
