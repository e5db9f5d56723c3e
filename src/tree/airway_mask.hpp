#pragma once
/// Central airways from a CT airway lumen segmentation: the centreline tree with a radius per point, as a
/// CentrelineGraph that takes the same import path as centreline files (central_airways_from_graph).
/// The mask is read in src/geometry/image_io.cpp (read_binary_mask); this stage works on voxels only.
///
/// Steps:
///  1. Component: the largest 26-connected component of the lumen (ties: the one holding the first voxel
///     in memory order).
///  2. Distance: d = exact Euclidean distance from each lumen voxel centre to the nearest non-lumen voxel
///     centre (Maurer et al. 2003, distance_map.hpp); the component's bounding box gets a one-voxel margin
///     of non-lumen, so a lumen cut by the image border ends flat there.
///  3. Skeleton, TEASAR (Sato et al. 2000, Proc 8th Pacific Conf Computer Graphics and Applications, 281-289): from the deepest voxel
///     (largest d), Dijkstra over the 26-neighbourhood on the plain path length (the distance-from-root
///     field) and on a penalised length, step x (d_max / d)^penalty_exponent averaged over the step's two
///     voxels (the penalised distance-from-root field: paths keep to the middle of the lumen). The valid
///     voxel farthest from the root along the lumen is joined to the skeleton by its penalised shortest
///     path; every voxel within invalidation_scale x d + invalidation_offset of each new path voxel is
///     made invalid; repeat until no voxel is valid. The paths form a tree (one shortest-path tree).
///  4. Radii: r = d - h/2 per skeleton point (h the smallest voxel edge): d reaches the nearest outside
///     voxel centre, the lumen's digital boundary lies half a voxel before it.
///  5. Trachea: among the skeleton's end points, the one whose end branch has the largest radius (the
///     median of its points' radii); ends within 10 % of that radius tie and the most superior (LPS +z)
///     wins. The tree is re-rooted there.
///  6. Spurs: a terminal branch whose length beyond its parent's lumen (its length minus the radius at its
///     branch point) is shorter than spur_radii of its own radii is removed; repeated until none is left
///     (a branch point left with one child joins its two branches).
///  7. Reliable depth: a branch is kept when its radius is at least cut_radius_voxels voxel edges (the
///     geometric mean edge, cbrt of the voxel volume) and its parent is kept; smaller branches and
///     everything below them are cut. A branch's radius is the median of the radii of its points that lie
///     outside its parent's lumen (farther from the branch point than the radius there); the root
///     branch uses all its points.
///  8. Lungs (when a lobe image on the same grid is given): the largest component must have a voxel in a
///     lobe (else InputError naming the file); a terminal branch is trimmed back to its last point inside
///     a lobe, or removed when it has none (repeated), so every terminal of the result ends in the lungs.
///  The graph holds the remaining skeleton points (their voxel centres, LPS metres, through the grid's
///  direction) with their radii, one segment per skeleton link; a child branch's points inside its
///  parent's lumen are left out (their radius measures the parent), its first point outside joins the
///  branch point directly. root = the tracheal end.
///  Anisotropic voxels: radii of airways running across thick slices are too large by up to half the
///  slice spacing (the distance to the wall is measured to voxel centres).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "geometry/label_image.hpp"
#include "tree/centreline_graph.hpp"

namespace lungdose::tree {

/// Parameters of the extraction (not case keys; the defaults are the documented method).
struct AirwayMaskOptions {
  /// Exponent p of the centring penalty (d_max / d)^p, in [1, 16].
  double penalty_exponent = 16;
  /// Invalidation radius around a skeleton point = invalidation_scale x d + invalidation_offset x h
  /// (Sato et al. 2000's tube), scale in [1, 4], offset in voxel edges [0, 5].
  double invalidation_scale = 2.0;
  double invalidation_offset = 1.0;
  /// A terminal branch is a spur when its length beyond its parent's lumen is under this many of its
  /// own radii, in [0, 10].
  double spur_radii = 2.0;
  /// Masks whose largest voxel edge exceeds this many times the smallest are resampled to isotropic
  /// voxels of the smallest edge first (shape-based interpolation), >= 1.
  double anisotropy_limit = 1.5;
  /// Smallest radius kept, in voxel edges (geometric mean edge), in [0.5, 10].
  double cut_radius_voxels = 1.5;

  /// Throws InternalError for a value outside its range (these are not user input).
  void check() const;
};

/// One branch of the extracted tree (a chain of skeleton points between branch points or ends).
struct AirwayMaskBranch {
  std::int32_t parent = -1;     ///< index into branches, -1 for the trachea; parents before children
  std::int32_t generation = 0;  ///< 0 = the trachea, +1 per branching
  Vec3 proximal, distal;        ///< [m], LPS: branch point (or tracheal end) and distal end
  double length = 0;            ///< along the skeleton [m]
  double radius = 0;            ///< median radius of its points outside the parent's lumen [m]
  std::int32_t points = 0;      ///< skeleton points of the branch, its proximal branch point excluded
};

/// What the extraction found (tree_stats.json "airway_mask").
struct AirwayMaskReport {
  std::string source;
  std::int64_t lumen_voxels = 0;      ///< non-zero voxels of the mask
  std::int32_t components = 0;        ///< 26-connected components of the lumen
  std::int64_t component_voxels = 0;  ///< voxels of the largest one
  std::int32_t skeleton_points = 0;   ///< TEASAR skeleton before pruning
  std::int32_t skeleton_ends = 0;
  std::int32_t spurs_removed = 0;
  std::int32_t junctions_merged = 0;              ///< inner branches inside their parent's lumen, contracted
  std::int32_t branch_points_moved = 0;          ///< step 9
  std::int32_t branches_cut = 0;                 ///< branches (with their subtrees) below the cut radius
  std::int32_t trimmed_outside_lungs = 0;        ///< terminal branches shortened to their last point in a lobe
  std::int32_t removed_outside_lungs = 0;        ///< terminal branches with no point in a lobe
  double voxel_edge = 0;                         ///< geometric mean voxel edge of the mask [m]
  double resampled_voxel_edge = 0;               ///< isotropic edge the skeleton was found on [m], 0: not resampled
  double cut_radius = 0;                         ///< [m]
  double trachea_radius = 0;                     ///< [m]
  std::vector<AirwayMaskBranch> branches;        ///< the result, parents before children

  std::int32_t bifurcations() const;  ///< branches with two or more children
  std::int32_t max_generation() const;
  /// Counts and radii per generation, the settings and counts above; lengths in mm.
  nlohmann::json to_json() const;
};

/// Extract the central airway centrelines of a lumen mask.
/// @param lumen   1 = lumen, 0 = not, one per voxel of `grid` (ImageGeometry order)
/// @param source  the mask's file name, for messages and CentrelineGraph::source ("airway mask <source>")
/// @param lungs   optional lobe labels on the same grid (step 8); nullptr: no lung checks
/// @throws InputError naming `source` for an empty mask, a component with no voxel in the lungs, or no
///         branch left that ends inside the lungs.
/// @post the graph is a tree rooted at `root`, every radius > 0, every terminal inside a lobe (when
///       `lungs` is given). Deterministic (no threads, ties broken by voxel index).
CentrelineGraph airway_mask_centrelines(const std::vector<std::uint8_t>& lumen, const geometry::ImageGeometry& grid,
                                        const std::string& source, const geometry::LabelImage* lungs = nullptr,
                                        const AirwayMaskOptions& opts = {}, AirwayMaskReport* report = nullptr);

}  // namespace lungdose::tree
