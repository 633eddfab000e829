"""Kinematic simulator (SIMULATION): implements the world interfaces with collision, grasp, place and pour rules."""
