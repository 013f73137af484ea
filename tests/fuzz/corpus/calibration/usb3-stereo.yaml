%YAML:1.0
---
# TEMPLATE for graphs/usb3-stereo.yaml: two 1280x1024 USB3 Vision cameras (4 mm lens: f ~ 800 px)
# on a 0.15 m baseline. Replace with lz-calibrate's output for your rig.
image_size: [ 1280, 1024 ]
K1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 800.0, 0.0, 640.0, 0.0, 800.0, 512.0, 0.0, 0.0, 1.0 ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.12, 0.09, 0.0, 0.0, 0.0 ]
K2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 800.0, 0.0, 640.0, 0.0, 800.0, 512.0, 0.0, 0.0, 1.0 ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.12, 0.09, 0.0, 0.0, 0.0 ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -0.15, 0.0, 0.0 ]
