# 9: the 6 turned by half a turn: a large arc up the right side into the loop
name: "9"
advance: 0.65
strokes:
  - [[0.08, 0.03],
     {arc: {via: [0.4547, 0.2759], to: [0.6, 0.7]}},
     {arc: {via: [0.45, 0.9598], to: [0.15, 0.9598]}},
     {arc: {via: [0, 0.7], to: [0.15, 0.4402]}},
     {arc: {via: [0.45, 0.4402], to: [0.6, 0.7]}}]
