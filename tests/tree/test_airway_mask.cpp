#include <gtest/gtest.h>

#include <cmath>

#include "core/timer.hpp"
#include "core/units.hpp"
#include "geometry/build_subject.hpp"
#include "geometry/image_io.hpp"
#include "tree/airway_mask.hpp"
#include "tree/central_airways.hpp"

using namespace lungdose;
using namespace lungdose::tree;

namespace {

const geometry::Subject& synthetic_adult() {
  static const geometry::Subject s = [] {
    geometry::SubjectOptions o;
    o.source = geometry::SubjectSource::Synthetic;
    o.synthetic.height = 1.75;
    o.synthetic.gas_volume = 3.5e-3;
    o.synthetic.voxel_size = 2e-3;
    o.synthetic.lobe_fraction_target = {0.179, 0.093, 0.265, 0.231, 0.232};
    return geometry::build_subject(o);
  }();
  return s;
}

struct Voxelised {
  geometry::ImageGeometry grid;
  std::vector<std::uint8_t> lumen;
};

/// Voxelise airways as cylinders (flat ends) plus a ball of the parent's radius at every branch point;
/// the grid's top face cuts the trachea at its proximal end, as a CT's field of view does.
Voxelised voxelise(const CentralAirways& ca, const Vec3& spacing) {
  Vec3 lo{1e9, 1e9, 1e9}, hi{-1e9, -1e9, -1e9};
  for (std::int32_t a = 0; a < ca.airway_count(); ++a)
    for (std::int32_t nd : {ca.proximal_node[a], ca.distal_node[a]})
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min(lo[d], ca.node_position[nd][d] - ca.radius[a]);
        hi[d] = std::max(hi[d], ca.node_position[nd][d] + ca.radius[a]);
      }
  const double top = ca.node_position[ca.proximal_node[0]].z;
  Voxelised v;
  auto& g = v.grid;
  g.spacing = spacing;
  for (int d = 0; d < 3; ++d) {
    g.origin[d] = lo[d] - 3 * spacing[d];
    g.size[d] = int(std::ceil((hi[d] - lo[d]) / spacing[d])) + 7;
  }
  g.size[2] = int(std::floor((top - g.origin.z) / spacing.z)) + 1;  // last slice centre just below the top
  v.lumen.assign(g.voxel_count(), 0);
  const auto kids = ca.child_counts();
  for (std::int32_t a = 0; a < ca.airway_count(); ++a) {
    const Vec3 p = ca.node_position[ca.proximal_node[a]], q = ca.node_position[ca.distal_node[a]];
    const double r = ca.radius[a], len = norm(q - p);
    const Vec3 e = (q - p) / len;
    const bool ball = kids[a] > 0;
    std::array<int, 3> i0{}, i1{};
    for (int d = 0; d < 3; ++d) {
      i0[d] = std::max(0, int(std::floor((std::min(p[d], q[d]) - r - g.origin[d]) / spacing[d])));
      i1[d] = std::min(g.size[d] - 1, int(std::ceil((std::max(p[d], q[d]) + r - g.origin[d]) / spacing[d])));
    }
    for (int k = i0[2]; k <= i1[2]; ++k)
      for (int j = i0[1]; j <= i1[1]; ++j)
        for (int i = i0[0]; i <= i1[0]; ++i) {
          const Vec3 x = g.position(i, j, k);
          const double t = dot(x - p, e);
          const Vec3 radial = x - p - e * t;
          const bool in_cylinder = t >= 0 && t <= len && dot(radial, radial) <= r * r;
          const bool in_ball = ball && dot(x - q, x - q) <= r * r;
          if (in_cylinder || in_ball) v.lumen[g.index(i, j, k)] = 1;
        }
  }
  return v;
}

}  // namespace

TEST(AirwayMaskExplore, Template) {
  const auto& s = synthetic_adult();
  const auto ca = fit_central_airways(s, TreeOptions{});
  for (std::int32_t a = 0; a < ca.airway_count(); ++a)
    printf("T %d p%d r %.2f L %.1f %s\n", a, ca.parent[a], ca.radius[a] * 1e3,
           norm(ca.node_position[ca.distal_node[a]] - ca.node_position[ca.proximal_node[a]]) * 1e3, ca.name[a].c_str());
  for (double h : {0.5e-3, 0.6e-3, 0.8e-3}) {
    const auto v = voxelise(ca, {h, h, h});
    AirwayMaskReport rep;
    Stopwatch sw;
    const auto graph = airway_mask_centrelines(v.lumen, v.grid, "template", nullptr, {}, &rep);
    printf("h %.2f: %d x %d x %d, %.2f s\n%s\n", h * 1e3, v.grid.size[0], v.grid.size[1], v.grid.size[2], sw.seconds(),
           rep.to_json().dump().c_str());
    // Match template airways to branches: root to root, children by nearest distal end.
    std::vector<std::int32_t> match(ca.airway_count(), -1);
    match[0] = 0;
    double worst_bp = 0, worst_r = 0;
    for (std::int32_t a = 1; a < ca.airway_count(); ++a) {
      const std::int32_t pb = match[ca.parent[a]];
      if (pb < 0) continue;
      double best = 1e9;
      for (std::size_t b = 0; b < rep.branches.size(); ++b)
        if (rep.branches[b].parent == pb) {
          const double dd = norm(rep.branches[b].distal - ca.node_position[ca.distal_node[a]]);
          if (dd < best) best = dd, match[a] = std::int32_t(b);
        }
    }
    for (std::int32_t a = 0; a < ca.airway_count(); ++a) {
      if (match[a] < 0) { printf("  T%d unmatched\n", a); continue; }
      const auto& b = rep.branches[std::size_t(match[a])];
      const double bp = a > 0 ? norm(b.proximal - ca.node_position[ca.proximal_node[a]]) / h : 0;
      const double rr = b.radius / ca.radius[a] - 1;
      worst_bp = std::max(worst_bp, bp);
      worst_r = std::max(worst_r, std::abs(rr));
      if (a > 0 && ca.child_counts()[a] > 0) printf("  node of T%d at (%.2f %.2f %.2f)\n", a, ca.node_position[ca.distal_node[a]].x*1e3, ca.node_position[ca.distal_node[a]].y*1e3, ca.node_position[ca.distal_node[a]].z*1e3);
      printf("  T%d -> B%d bp %.2f vox, r %.2f/%.2f (%+.1f%%)\n", a, match[a], bp, b.radius * 1e3, ca.radius[a] * 1e3, 100 * rr);
    }
    printf("worst bp %.2f vox, worst r %.1f%%\n", worst_bp, 100 * worst_r);
  }
}

TEST(AirwayMaskExplore, RealMasks) {
  for (const char* f : {"data/real/qin-airway-segmentation/github_demo_seg.nii.gz",
                        "data/real/bronchipy-airway-lumen/fixed_lumen_segmentation.nii.gz"}) {
    const std::string path = std::string(LUNGDOSE_SOURCE_DIR) + "/" + f;
    geometry::ImageGeometry g;
    Stopwatch sw;
    const auto mask = geometry::read_binary_mask(path, 0, g);
    const double t_read = sw.seconds();
    AirwayMaskReport rep;
    sw = Stopwatch();
    const auto graph = airway_mask_centrelines(mask, g, path, nullptr, {}, &rep);
    printf("%s: read %.2f s, extract %.2f s\n%s\n", f, t_read, sw.seconds(), rep.to_json().dump().c_str());
    for (std::size_t i = 0; i < rep.branches.size(); ++i) {
      const auto& b = rep.branches[i];
      printf("  %zu p%d g%d r %.2f L %.1f  (%.1f %.1f %.1f)->(%.1f %.1f %.1f)\n", i, b.parent, b.generation, b.radius*1e3, b.length*1e3,
             b.proximal.x*1e3, b.proximal.y*1e3, b.proximal.z*1e3, b.distal.x*1e3, b.distal.y*1e3, b.distal.z*1e3);
    }
  }
}
