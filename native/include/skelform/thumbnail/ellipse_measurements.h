// Elliptic cross-sections and the body measurements (RW, RH) of §3.2.2: the map between the
// semi-axes of an ellipse and the mean |dy|, |dz| its arc-length samples measure. Used by the
// measurement (stored RW/RH of fitted ellipses) and the fit (d-cylinder radii from RW/RH).
#pragma once

#include <array>

namespace skelform {

// Ellipse semi-axes (alpha, beta) whose cross-section, sampled uniformly in arc length (as the
// weighted samples of measure_parts are), has mean |dy| = rw and mean |dz| = rh. For a circle
// of radius r, rw = rh = 2r/pi. Using RW, RH themselves as radii would shrink every part by
// 2/pi; this inverts the measurement exactly for elliptic cross-sections.
std::array<double, 2> ellipse_radii_from_measurements(double rw, double rh);

// The forward map: (rw, rh) = arc-length means of |dy|, |dz| over the ellipse with semi-axes
// (alpha along y, beta along z); ellipse_radii_from_measurements inverts it.
std::array<double, 2> ellipse_measurements_from_radii(double alpha, double beta);

}  // namespace skelform
