# free_thresh above occupied_thresh
image: small.pgm
resolution: 0.5
origin: [-1.0, -0.5, 0.0]
negate: 0
occupied_thresh: 0.3
free_thresh: 0.6
