# L: stem and foot in one stroke
name: "L"
advance: 0.55
strokes:
  - [[0, 1], [0, 0], [0.5, 0]]
