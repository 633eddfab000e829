"""Live viewer: tree status and the 3D scene in a browser."""
