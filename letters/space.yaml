# The space: no strokes, only an advance (with the spacing on both sides, the gap between words)
name: " "
advance: 0.4
strokes: []
