"""Scene model, robot description and state, robot/camera interfaces."""
