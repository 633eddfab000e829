width: 320
height: 180
fx: 160.0
fy: 160.0
cx: 159.5
cy: 89.5
baseline: 0.063
