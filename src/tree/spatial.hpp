#pragma once
/// Internal helpers of the tree stage: lobe voxel lists and a nearest-point index (nanoflann k-d tree,
/// Blanco & Rai 2014). Not part of the stage's public interface.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <nanoflann.hpp>
#include <vector>

#include "core/vec3.hpp"
#include "geometry/label_image.hpp"

namespace lungdose::tree::detail {

/// Linear voxel indices of each lobe (RUL..LLL), ascending.
struct LobeVoxels {
  std::array<std::vector<std::int32_t>, 5> voxels;
};
LobeVoxels collect_lobe_voxels(const geometry::LabelImage& image);

/// Centre of voxel v [m].
inline Vec3 voxel_centre(const geometry::ImageGeometry& g, std::size_t v) {
  const std::size_t nx = std::size_t(g.size[0]), ny = std::size_t(g.size[1]);
  const std::size_t i = v % nx, j = (v / nx) % ny, k = v / (nx * ny);
  return g.position(double(i), double(j), double(k));
}

/// Linear index of the voxel containing p (nearest centre), or -1 outside the grid.
inline std::int64_t voxel_of(const geometry::ImageGeometry& g, const Vec3& p) {
  const Vec3 c = g.continuous_index(p);
  const long i = std::lround(c.x), j = std::lround(c.y), k = std::lround(c.z);
  if (!g.inside(int(i), int(j), int(k))) return -1;
  return std::int64_t(g.index(int(i), int(j), int(k)));
}

/// Nearest-point queries over a fixed point set. Queries are const and thread-safe; results depend
/// only on the point set and its order (ties go to whichever point the fixed k-d tree visits first).
class PointIndex {
 public:
  explicit PointIndex(std::vector<Vec3> points) : cloud_{std::move(points)} {
    index_ = std::make_unique<Tree>(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(12));
  }
  PointIndex(const PointIndex&) = delete;  // the k-d tree refers to cloud_
  PointIndex& operator=(const PointIndex&) = delete;
  std::size_t size() const { return cloud_.points.size(); }
  /// Index of the point nearest to q; @pre size() > 0.
  std::int32_t nearest(const Vec3& q) const {
    double d2 = 0;
    return nearest(q, d2);
  }
  /// Same, and its squared distance [m^2] in `d2`.
  std::int32_t nearest(const Vec3& q, double& d2) const {
    const double query[3] = {q.x, q.y, q.z};
    std::uint32_t idx = 0;
    index_->knnSearch(query, 1, &idx, &d2);
    return std::int32_t(idx);
  }
  /// Indices of the points within `radius` [m] of q (closed ball), ascending, into `out`.
  void within(const Vec3& q, double radius, std::vector<std::uint32_t>& out,
              std::vector<std::pair<std::uint32_t, double>>& scratch) const {
    const double query[3] = {q.x, q.y, q.z};
    scratch.clear();
    index_->radiusSearch(query, radius * radius * (1 + 1e-12), scratch, nanoflann::SearchParams(32, 0, false));
    out.clear();
    for (const auto& m : scratch) out.push_back(m.first);
    std::sort(out.begin(), out.end());
  }
  const Vec3& point(std::size_t i) const { return cloud_.points[i]; }

 private:
  struct Cloud {
    std::vector<Vec3> points;
    std::size_t kdtree_get_point_count() const { return points.size(); }
    double kdtree_get_pt(std::size_t i, std::size_t d) const { return points[i][int(d)]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const {
      return false;
    }
  };
  using Tree =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, std::uint32_t>;
  Cloud cloud_;
  std::unique_ptr<Tree> index_;
};

}  // namespace lungdose::tree::detail
