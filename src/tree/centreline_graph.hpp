#pragma once
/// A centreline graph as it comes from a file or from a CT airway mask, before it becomes airways:
/// points with radii joined by segments (a polyline network). Physics on it lives in the tree stage;
/// files are read in src/io/.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace lungdose::tree {

struct CentrelineGraph {
  std::vector<Vec3> point;                              ///< [m], LPS, subject frame
  std::vector<double> radius;                           ///< [m] per point, > 0 (lumen radius)
  std::vector<std::array<std::int32_t, 2>> segment;     ///< point index pairs (undirected)
  std::int32_t root = -1;   ///< index of the tracheal inlet point, or -1: the importer chooses
                            ///< (the end point with the largest radius, the most superior on ties)
  std::string source;       ///< file name or "airway mask <file>" for messages
};

}  // namespace lungdose::tree
