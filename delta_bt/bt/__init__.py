"""Behavior-tree executive: behaviours, plan-to-tree compiler, YAML trees, blackboard."""
