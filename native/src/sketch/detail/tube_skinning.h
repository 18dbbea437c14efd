// Skinning weights over a skeleton's segments (beyond §5.3-5.4, where parts are rigid): each
// skeleton segment is a bone; a vertex's weights depend only on its arc-length parameter along
// the skeleton. Inside a segment the weight of that segment is 1. Around each joint (a key point
// shared by two segments) the two weights blend linearly over a window of half-width w, from
// 1/0 at arc distance w before the joint through 1/2, 1/2 at the joint to 0/1 at w after it.
// Rows always sum to 1 and change by at most (arc step) / (2 w) between two parameters, so
// bending a joint neither tears the shared ring apart nor collapses it onto one bone.
#pragma once

#include <vector>

namespace skelform::sketch::detail {

// key_arc: arc length of K_0..K_m (increasing; closed loops: K_m = loop length, the repeated
// K_0), giving m segments. window[i]: half-width at key point i (ignored at the ends of an open
// skeleton; closed loops blend at K_0 between the last and the first segment, using window[0]).
// Windows are clipped to a quarter of each neighbouring segment so blends never overlap.
// Returns, for every arc value, m weights (row-major, arcs.size() x m).
std::vector<double> segment_weights(const std::vector<double>& arcs, const std::vector<double>& key_arc,
                                    const std::vector<double>& window, bool closed);

}  // namespace skelform::sketch::detail
