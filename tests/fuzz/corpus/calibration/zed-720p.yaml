%YAML:1.0
---
# ZED-like calibration for graphs/zed-720p.yaml: 1280x720 per eye (HD720 mode, 2560x720 side by side),
# f ~ 700 px, 0.12 m baseline, mild barrel distortion, 0.2 deg roll between the eyes (typical of a
# factory ZED file). Replace with your camera's values (ZED: SN<serial>.conf [LEFT_CAM_HD]/[RIGHT_CAM_HD],
# or lz-calibrate).
image_size: [ 1280, 720 ]
K1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 699.5, 0.0, 641.2, 0.0, 699.5, 361.8, 0.0, 0.0, 1.0 ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.1721, 0.0264, 0.0003, -0.0002, 0.0 ]
K2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 700.1, 0.0, 638.9, 0.0, 700.1, 358.4, 0.0, 0.0, 1.0 ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.1705, 0.0251, -0.0001, 0.0002, 0.0 ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 0.9999939076577904, -0.003490651415223732, 0.0, 0.003490651415223732, 0.9999939076577904, 0.0, 0.0, 0.0, 1.0 ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -0.12, 0.0001, -0.0003 ]
