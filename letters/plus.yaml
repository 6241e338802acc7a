# +: the upright, then the bar
name: "+"
advance: 0.65
strokes:
  - [[0.3, 0.2],
     [0.3, 0.8]]
  - [[0, 0.5],
     [0.6, 0.5]]
