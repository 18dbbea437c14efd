"""The one number formatter of the written files (bpy-free): 6 significant digits, locale-free.

Six significant digits (relative to the value) stay below a voxel at resolution 512 unless the
model sits more than ~100 sizes away from the origin; the output is deterministic.
"""

SIGNIFICANT_DIGITS = 6


def significant(x, digits=SIGNIFICANT_DIGITS):
    """x rounded to `digits` significant digits, as a float (compact JSON numbers); 0.0 for
    zero of either sign."""
    x = float(x)
    if x == 0.0:
        return 0.0
    return float(f"{x:.{digits}g}")


def number_text(x, digits=SIGNIFICANT_DIGITS):
    """x as text with `digits` significant digits (OBJ/MTL numbers); "0" for zero of either sign."""
    s = f"{float(x):.{digits}g}"
    return "0" if s in ("-0", "0") else s
