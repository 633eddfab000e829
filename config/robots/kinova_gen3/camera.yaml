# ZED-Mini-like rectified stereo pair on the wrist (see kinova_gen3.urdf: camera_*_optical_frame).
# Intrinsics of the left camera at the default rendering resolution, 640 x 360 px.
# About 90 deg horizontal field of view: fx = (640 / 2) / tan(45 deg) = 320 px (the ZED Mini's
# 1280 x 720 mode has fx of about 640 px; this is that mode at half resolution).
left_frame: camera_left_optical_frame
right_frame: camera_right_optical_frame
width: 640
height: 360
fx: 320.0
fy: 320.0
cx: 319.5
cy: 179.5
baseline: 0.063      # m, right camera at +x of the left optical frame
min_depth: 0.1       # m, the ZED Mini's nearest depth
max_depth: 3.0       # m, farther readings are dropped as the sensor would
