"""Motion: IK (placo) and joint paths; global planning and last-inch tracking build on these."""
