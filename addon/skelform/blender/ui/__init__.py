"""The 3D View sidebar (panel)."""
