"""Skills: trajectory and mesh databases, demonstration parsing, retargeting."""
