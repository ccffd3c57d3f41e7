%YAML:1.0
---
format: sightline-floor-model
space: rgb
mean: !!opencv-matrix
   rows: 3
   cols: 1
   dt: f
   data: [ 0.4, 0.35, 0.3 ]
variance: !!opencv-matrix
   rows: 3
   cols: 1
   dt: f
   data: [ 0.01, 0.01, 0.02 ]
modes_k: 1000
per_pixel: 0
