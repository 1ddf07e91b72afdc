%YAML:1.0
---
image_width: 1920
image_height: 1200
camera_names:
   - cam0
   - cam1
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.4005000000000000e+03, 0., 9.5950000000000000e+02, 0.,
       1.4012500000000000e+03, 5.9950000000000000e+02, 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 8
   dt: d
   data: [ -2.5000000000000000e-01, 8.0000000000000002e-02,
       1.0000000000000000e-03, -1.0000000000000000e-03,
       -2.0000000000000000e-02, 1.0000000000000000e-02,
       2.0000000000000000e-03, 1.0000000000000000e-03 ]
M2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1390., 0., 950., 0., 1390., 610., 0., 0., 1. ]
D2: !!opencv-matrix
   rows: 1
   cols: 4
   dt: d
   data: [ -2.0000000000000001e-01, 5.0000000000000003e-02, 0., 0. ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 0., 0., 1., -1., 0., 0., 0., -1., 0. ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -3.5000000000000000e+00, 1.0000000000000009e-01,
       4.1999999999999993e+00 ]
cam1_from_world_R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 0., -1., 0., 0., 0., -1., 1., 0., 0. ]
cam1_from_world_T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 1.0000000000000001e-01, 1.2000000000000000e+00,
       3.5000000000000000e+00 ]
