# E: top bar, stem and bottom bar in one stroke, then the middle bar
name: "E"
advance: 0.6
strokes:
  - [[0.55, 1], [0, 1], [0, 0], [0.55, 0]]
  - [[0, 0.52], [0.45, 0.52]]
