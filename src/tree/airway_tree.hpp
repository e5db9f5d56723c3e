#pragma once
/// Stage 2 output: the conducting airway tree and its alveolar clusters (docs/MODEL.md section 2), as flat
/// structure-of-arrays in topological order: an airway's parent has a smaller id, so a top-down sweep
/// is `for (a = 0; a < n; ++a)` and a bottom-up sweep is the reverse loop. No pointer graphs.
/// Airway 0 is the trachea. Children of an airway are contiguous: first_child .. first_child+child_count-1.
/// Every terminal airway (child_count == 0) drains exactly one alveolar cluster.
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace lungdose::tree {

inline constexpr std::int32_t kNone = -1;

struct AirwayTree {
  // Nodes (airway end points) [m], LPS.
  std::vector<Vec3> node_position;

  // Airways (one entry per airway id).
  std::vector<std::int32_t> proximal_node, distal_node;
  std::vector<std::int32_t> parent;           ///< kNone for the trachea
  std::vector<std::int32_t> first_child;      ///< kNone for terminals
  std::vector<std::int8_t> child_count;       ///< 0 (terminal), 1 or 2 (or more for imported trees)
  std::vector<double> radius;                 ///< [m]
  std::vector<double> length;                 ///< [m]
  std::vector<std::int16_t> generation;       ///< 0 = trachea
  std::vector<std::int16_t> horsfield_order;  ///< 1 at terminals; 1 + max over children
  std::vector<std::int16_t> strahler_order;   ///< 1 at terminals
  std::vector<std::uint8_t> lobe;             ///< 1..5 (RUL..LLL); 0 for trachea and main bronchi
  std::vector<double> branching_angle;        ///< angle to the parent's direction [rad]; 0 for trachea
  std::vector<std::uint8_t> is_central;       ///< 1 if from the template/import, 0 if grown
  std::vector<std::int32_t> cluster_of;       ///< cluster id of a terminal airway, kNone otherwise

  // Alveolar clusters (one per terminal airway).
  std::vector<std::int32_t> cluster_airway;  ///< terminal airway feeding the cluster
  std::vector<Vec3> cluster_position;        ///< centroid of the drained voxels [m]
  std::vector<double> cluster_volume;        ///< gas volume at the imaged state [m^3]
  std::vector<std::uint8_t> cluster_lobe;    ///< 1..5
  std::vector<std::uint8_t> cluster_region;  ///< region/disease flag (0 = none)
  /// Voxels drained by each cluster, CSR: voxels of cluster c are
  /// cluster_voxels[cluster_voxel_offset[c] .. cluster_voxel_offset[c+1]).
  std::vector<std::int64_t> cluster_voxel_offset;
  std::vector<std::int32_t> cluster_voxels;
  /// Share of each listed voxel's gas volume drained by the cluster (parallel to cluster_voxels),
  /// in (0, 1]. It is 1 except where a cluster would otherwise drain no voxel at all: such a cluster
  /// shares the voxel its terminal ends in with that voxel's owner, in equal parts. The shares of any
  /// voxel sum to 1, so cluster volumes sum to the lung gas volume.
  std::vector<double> cluster_voxel_fraction;

  std::int32_t airway_count() const { return std::int32_t(parent.size()); }
  std::int32_t cluster_count() const { return std::int32_t(cluster_airway.size()); }
  bool is_terminal(std::int32_t a) const { return child_count[a] == 0; }
  Vec3 proximal(std::int32_t a) const { return node_position[proximal_node[a]]; }
  Vec3 distal(std::int32_t a) const { return node_position[distal_node[a]]; }
  /// Unit vector from the proximal to the distal node.
  Vec3 direction(std::int32_t a) const { return normalized(distal(a) - proximal(a)); }
};

/// Recompute the fields that follow from the topology and the node positions: length, generation,
/// Horsfield and Strahler order, branching angle. Needs node_position, proximal_node, distal_node,
/// parent, first_child, child_count. Strahler (1957): 1 at terminals; a parent takes the largest child
/// order, plus one when at least two children share it. Horsfield (1971): 1 + the largest child order.
void compute_derived_fields(AirwayTree& tree);

/// Reorder a tree given with parents before children (but children not necessarily contiguous) into the
/// canonical layout: breadth-first from airway 0, children contiguous in their original relative order,
/// node 0 = proximal node of airway 0 and node a+1 = distal node of airway a. Fills first_child and
/// child_count, and permutes every per-airway array that is non-empty. Clusters must not exist yet.
/// @return the new id of each old airway id.
std::vector<std::int32_t> canonicalize(AirwayTree& tree);

/// Check every structural invariant (topological order, child ranges, lengths match nodes, radii
/// positive, one cluster per terminal, ...). Throws InternalError naming the first violation.
void check_invariants(const AirwayTree& tree);

}  // namespace lungdose::tree
