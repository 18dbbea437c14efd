// Private to the thumbnail family: the ends of a part's d-cylinder chain (docs/thumbnails.md,
// "Rounded free ends", "Proxies inside their source"). Not installed.
#pragma once
#include <array>
#include <vector>

#include "fit_state.h"

namespace skelform {
namespace detail {

// World point p in the coordinates of frame f (the transpose of its rotation).
std::array<double, 3> to_part_frame(const std::array<double, 3>& p, const PartFrame& f);

// Slices inside the parent at a part's joint end continue the part's first slice outside it.
void continue_joint_ends_into_parents(const std::vector<PartState*>& parts, double voxel_size);

// Caps on the free ends whose slices round off; sets every part's starting rings (Fig. 3.6a).
void find_rounded_free_ends(const std::vector<PartState*>& parts, double voxel_size);

// End rings at a part's parent moved (and shrunk) into the parent's fitted d-cylinders; with
// options.close_joint_gaps, an end ring a small gap beside the parent is moved onto it.
void keep_joint_ends_inside_parents(const std::vector<PartState*>& parts, double voxel_size,
                                    const ThumbnailFitOptions& options);

// Other flat end rings shrunk (then moved in) into the measured slice ellipse at their place.
void pull_flat_ends_inside(const std::vector<PartState*>& parts, const ShapeDescriptor& shape, double voxel_size);

}  // namespace detail
}  // namespace skelform
