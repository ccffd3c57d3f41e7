image_width: 640
image_height: 480
camera_name: "wide angle"
camera_matrix:
  rows: 3
  cols: 3
  data: [500, 0, 320, 0, 500, 240, 0, 0, 1]
distortion_model: rational_polynomial
distortion_coefficients:
  rows: 1
  cols: 8
  data: [-0.1, 0.01, 0, 0, 0, 0, 0, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 1, 0]
mount:
  height_m: 0.3
  pitch_deg: 20
  roll_deg: 0
  yaw_deg: 0
  x_m: 0.1
  y_m: 0
