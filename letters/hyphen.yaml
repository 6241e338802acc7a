# -: a short bar at mid height
name: "-"
advance: 0.5
strokes:
  - [[0.05, 0.45],
     [0.45, 0.45]]
