"""Kinematic simulator (SIMULATION): implements the world interfaces; collision, grasp, place and pour rules."""
