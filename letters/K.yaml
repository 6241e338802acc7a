# K: stem, upper arm down to the stem, leg from the arm
name: "K"
advance: 0.67
strokes:
  - [[0, 1], [0, 0]]
  - [[0.6, 1], [0, 0.4]]
  - [[0.2, 0.6], [0.62, 0]]
