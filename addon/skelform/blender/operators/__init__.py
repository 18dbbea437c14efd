"""The operators: Decompose into Parts (decompose_parts), Generate Thumbnail Proxy and Re-fit
Thumbnail (thumbnail_proxy). Registered by skelform.blender."""
