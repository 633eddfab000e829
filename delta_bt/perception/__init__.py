"""Perception: stereo depth, segmentation, 6D pose, point clouds."""
