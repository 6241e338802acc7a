# Y: left arm into the stem, then the right arm
name: "Y"
advance: 0.7
strokes:
  - [[0, 1], [0.325, 0.5], [0.325, 0]]
  - [[0.65, 1], [0.325, 0.5]]
