%YAML:1.0
   rows: 3
   cols: 1
   dt: f
ncv-matri 0gb
