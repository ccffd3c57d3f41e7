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
per_pixel: 1
mean_map: !!opencv-matrix
   rows: 200000
   cols: 200000
   dt: "3f"
   data: [ 0.1, 0.5, 0.0 ]
