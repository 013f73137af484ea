%YAML:1.0
---
# TEMPLATE for graphs/gige-stereo-mono8.yaml: two 1440x1080 Mono8 GigE cameras (e.g. 1/2.9" global
# shutter, 6 mm lens: f ~ 1400 px) on a 0.20 m baseline. Replace with lz-calibrate's output for your rig.
image_size: [ 1440, 1080 ]
K1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1400.0, 0.0, 720.0, 0.0, 1400.0, 540.0, 0.0, 0.0, 1.0 ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.08, 0.11, 0.0, 0.0, 0.0 ]
K2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1400.0, 0.0, 720.0, 0.0, 1400.0, 540.0, 0.0, 0.0, 1.0 ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.08, 0.11, 0.0, 0.0, 0.0 ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -0.2, 0.0, 0.0 ]
