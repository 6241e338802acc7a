# =: two bars
name: "="
advance: 0.65
strokes:
  - [[0, 0.65],
     [0.6, 0.65]]
  - [[0, 0.35],
     [0.6, 0.35]]
