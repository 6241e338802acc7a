# &: from the foot up the diagonal into the small upper loop (clockwise), down into the
# lower bowl (counter-clockwise) and out to the right; tangent continuous throughout
name: "&"
advance: 0.8
strokes:
  - [[0.75, 0],
     [0.1522, 0.6552],
     {arc: {via: [0.1008, 0.8084], to: [0.1794, 0.9496]}},
     {arc: {via: [0.3367, 0.9866], to: [0.47, 0.8953]}},
     {arc: {via: [0.4924, 0.7352], to: [0.3891, 0.6109]}},
     [0.1897, 0.5117],
     {arc: {via: [0.0446, 0.3196], to: [0.1105, 0.088]}},
     {arc: {via: [0.3351, 0.0012], to: [0.5397, 0.1281]}},
     [0.72, 0.42]]
