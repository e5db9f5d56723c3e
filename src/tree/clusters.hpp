#pragma once
/// Alveolar clusters (docs/MODEL.md section 2): one per terminal airway. Every lung voxel of a lobe drains to the
/// terminal airway of that lobe whose end point is nearest (a Voronoi partition of the lobe by terminal
/// ends, nanoflann k-d tree). A terminal that would drain no voxel shares the voxel its end lies in,
/// in equal parts with that voxel's owner. Cluster volume = sum over its voxels of share x gas
/// fraction x voxel volume (gas fraction from HU when given, else 1), so the cluster volumes sum to
/// the lung gas volume; position = gas-weighted centroid of its voxels; region flag = the most common
/// value of the subject's region mask among its voxels (0 when no mask).
#include "geometry/subject.hpp"
#include "tree/airway_tree.hpp"

namespace lungdose::tree {

/// Fill the cluster arrays and cluster_of. @pre topology final, terminals' lobes 1..5, every terminal
/// ends in a voxel of its lobe. @return number of clusters that share a voxel (no voxel of their own).
std::int32_t build_clusters(AirwayTree& tree, const geometry::Subject& subject);

}  // namespace lungdose::tree
