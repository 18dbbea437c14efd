"""Part colours shared by the Blender objects, PNG stills and (later) thumbnail proxies. bpy-free.

Colours are a fixed function of the part id, so the same part id has the same colour in every
output of every model (a contact sheet reads consistently) and runs are reproducible.
"""

import colorsys

# Golden-angle hue steps keep neighbouring ids far apart on the colour wheel; two alternating
# saturation/value levels separate ids whose hues come close after many steps.
_GOLDEN = 0.618033988749895


def part_color(part_id):
    """RGB in [0, 1] for a part id >= 0; unlabelled (-1 or less) is mid grey."""
    if part_id < 0:
        return (0.5, 0.5, 0.5)
    hue = (0.07 + part_id * _GOLDEN) % 1.0
    sat = 0.70 if part_id % 2 == 0 else 0.55
    val = 0.95 if (part_id // 2) % 2 == 0 else 0.80
    return colorsys.hsv_to_rgb(hue, sat, val)


def part_colors(num_parts):
    """List of num_parts RGB tuples."""
    return [part_color(i) for i in range(max(0, int(num_parts)))]


def part_color_bytes(part_id):
    """The same colour as 0-255 integers (for JSON and byte colour attributes)."""
    return [int(round(255 * c)) for c in part_color(part_id)]
