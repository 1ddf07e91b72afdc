<?xml version="1.0"?>
<opencv_storage>
<image_width>1920</image_width>
<image_height>1200</image_height>
<camera_names>
  cam0 cam1</camera_names>
<M1 type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    1.4005000000000000e+03 0. 9.5950000000000000e+02 0.
    1.4012500000000000e+03 5.9950000000000000e+02 0. 0. 1.</data></M1>
<D1 type_id="opencv-matrix">
  <rows>1</rows>
  <cols>8</cols>
  <dt>d</dt>
  <data>
    -2.5000000000000000e-01 8.0000000000000002e-02
    1.0000000000000000e-03 -1.0000000000000000e-03
    -2.0000000000000000e-02 1.0000000000000000e-02
    2.0000000000000000e-03 1.0000000000000000e-03</data></D1>
<M2 type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    1390. 0. 950. 0. 1390. 610. 0. 0. 1.</data></M2>
<D2 type_id="opencv-matrix">
  <rows>1</rows>
  <cols>4</cols>
  <dt>d</dt>
  <data>
    -2.0000000000000001e-01 5.0000000000000003e-02 0. 0.</data></D2>
<R type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    0. 0. 1. -1. 0. 0. 0. -1. 0.</data></R>
<T type_id="opencv-matrix">
  <rows>3</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    -3.5000000000000000e+00 1.0000000000000009e-01
    4.1999999999999993e+00</data></T>
<cam1_from_world_R type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    0. -1. 0. 0. 0. -1. 1. 0. 0.</data></cam1_from_world_R>
<cam1_from_world_T type_id="opencv-matrix">
  <rows>3</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    1.0000000000000001e-01 1.2000000000000000e+00 3.5000000000000000e+00</data></cam1_from_world_T>
</opencv_storage>
