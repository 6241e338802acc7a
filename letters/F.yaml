# F: top bar and stem in one stroke, then the middle bar
name: "F"
advance: 0.6
strokes:
  - [[0.55, 1], [0, 1], [0, 0]]
  - [[0, 0.52], [0.45, 0.52]]
