# A: two legs from the apex, then the bar
name: "A"
advance: 0.75
strokes:
  - [[0, 0], [0.35, 1], [0.7, 0]]
  - [[0.105, 0.3], [0.595, 0.3]]
