#pragma once
/// Hilum of each lung and the 10-shell central/peripheral map (Perring et al. 1994; Fleming et al.
/// 2004/2006): for a lung voxel x with hilum h,
/// rho = |x - h| / r_s, r_s the distance from h to the lung surface along the ray through x; shell k
/// holds rho in ((k-1)/10, k/10], i.e. shell = ceil(10 rho) limited to 1..10; shells 1-5 central.
///
/// Choices made here (no single published rule):
/// - Hilum: among the lung's voxels on the line parallel to x through the lung's centroid (same
///   antero-posterior y and cranio-caudal z as the centroid, within half a voxel, widened until the
///   line meets the lung), the medial-most one (towards the other lung), moved one voxel edge
///   laterally so that it lies inside the lung rather than on its surface.
/// - Surface along a ray: the LAST exit from the lung. A ray that leaves the lung and re-enters it
///   (across a notch or a concave medial face) measures r_s to the outermost surface, so every lung
///   voxel has rho <= 1 and a voxel beyond a gap is not pushed into the outermost shell.
/// - The lung surface is the 0.5 level of the trilinearly interpolated lung indicator (1 at lung voxel
///   centres, 0 elsewhere): a smooth surface through the boundary voxels. (The staircase of voxel
///   cubes jitters r_s by up to a voxel between neighbouring directions; on a 40-voxel ball the
///   interpolated level gives mean r_s within 0.03 voxel of the radius, sd 0.17 voxel.)
/// - r_s is tabulated per lung on an equal-angle cube map of ray directions (about one voxel of arc at
///   the farthest lung point, 16..160 texels per face edge; each ray marched inwards from the lung's
///   bounding box in half-voxel steps to its last voxel inside, then the 0.5 crossing refined by
///   bisection) and interpolated bilinearly per voxel. Where r_s jumps
///   between neighbouring directions (a ray grazing a lobe tip) the interpolation blurs the jump over
///   one texel; voxels whose interpolated rho exceeds 1 are put in shell 10.
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"
#include "geometry/label_image.hpp"

namespace lungdose::geometry {

/// Hilum points of the right [0] and left [1] lung [m] (rule above). Lungs are told apart by their
/// labels (1..3 right, 4..5 left); medial means towards the other lung's centroid along x.
/// Throws InputError when a lung has no voxels.
std::array<Vec3, 2> find_hila(const LabelImage& image);

/// Shell index 1..10 per voxel, 0 outside the lungs. side_of_voxel: 0 right lung, 1 left lung, -1 none;
/// each lung's shells are measured from its own hilum (hila[side]) to its own surface.
/// OpenMP; the result does not depend on the thread count.
/// @pre side_of_voxel.size() == grid.voxel_count()
std::vector<std::uint8_t> compute_shells(const ImageGeometry& grid, const std::vector<std::int8_t>& side_of_voxel,
                                         const std::array<Vec3, 2>& hila);

}  // namespace lungdose::geometry
