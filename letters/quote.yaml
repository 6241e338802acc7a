# ": two ticks at the cap height
name: '"'
advance: 0.3
strokes:
  - [[0.05, 1],
     [0.05, 0.72]]
  - [[0.25, 1],
     [0.25, 0.72]]
