#pragma once
/// Exact Euclidean distance transform of a binary voxel mask with anisotropic spacing: for every voxel
/// inside the mask, the distance from its centre to the nearest voxel centre outside it. Computed with
/// Maurer, Qi & Raghavan (2003), IEEE Trans PAMI 25:265 (linear time, exact), through ITK's
/// SignedMaurerDistanceMapImageFilter (Debian's ITK). Only this component's .cpp includes ITK headers.
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace lungdose::tree {

/// @param inside   1 inside, 0 outside; size[0]*size[1]*size[2] voxels, i fastest (ImageGeometry order)
/// @param size     voxels along i, j, k
/// @param spacing  voxel edges [m], each > 0
/// @return distance [m] per voxel: > 0 inside (>= the smallest spacing), 0 outside. Voxels beyond the
///         array are not counted as outside: give the mask a margin of outside voxels where that matters.
/// @pre at least one voxel is outside (else there is nothing to measure to).
std::vector<float> distance_to_outside(const std::vector<std::uint8_t>& inside, const std::array<int, 3>& size,
                                       const Vec3& spacing);

}  // namespace lungdose::tree
