#include "geometry/build_subject.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <map>

#include "core/error.hpp"
#include "core/units.hpp"
#include "geometry/image_io.hpp"
#include "geometry/lobe.hpp"
#include "geometry/shells.hpp"
#include "geometry/stl.hpp"
#include "geometry/synthetic.hpp"

namespace lungdose::geometry {

namespace {

std::string resolve(const std::string& path, const std::string& dir) {
  if (path.empty() || dir.empty() || std::filesystem::path(path).is_absolute()) return path;
  return (std::filesystem::path(dir) / path).string();
}

/// A grid that covers all meshes with a 2-voxel margin, identity direction.
ImageGeometry grid_around(const std::array<TriangleMesh, 5>& meshes, double voxel) {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto& m : meshes) {
    Vec3 a, b;
    m.bounds(a, b);
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], a[d]);
      hi[d] = std::max(hi[d], b[d]);
    }
  }
  ImageGeometry g;
  g.spacing = {voxel, voxel, voxel};
  for (int d = 0; d < 3; ++d) {
    g.origin[d] = lo[d] - 2 * voxel;
    g.size[d] = int(std::ceil((hi[d] - lo[d]) / voxel)) + 5;
  }
  return g;
}

void finish_subject(Subject& s) {
  const auto& g = s.image.geometry;
  const double vv = g.voxel_volume();
  s.lobe_volume.fill(0);
  s.lobe_gas_volume.fill(0);
  s.bbox_min = {1e300, 1e300, 1e300};
  s.bbox_max = {-1e300, -1e300, -1e300};
  std::vector<std::int8_t> side(g.voxel_count(), -1);
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i) {
        const auto v = g.index(i, j, k);
        const auto lab = s.image.labels[v];
        if (!is_lobe_label(lab)) continue;
        s.lobe_volume[lab - 1] += vv;
        s.lobe_gas_volume[lab - 1] += vv * s.image.gas_fraction_of(v);
        side[v] = std::int8_t(side_of(Lobe(lab)));
        const Vec3 p = g.position(i, j, k);
        for (int d = 0; d < 3; ++d) {
          s.bbox_min[d] = std::min(s.bbox_min[d], p[d]);
          s.bbox_max[d] = std::max(s.bbox_max[d], p[d]);
        }
      }
  s.hilum = find_hila(s.image);
  s.shells = compute_shells(g, side, s.hilum);
}

/// Region flags of the built-in basal-peripheral lower-lobe region (needs the shell map).
std::vector<std::uint8_t> basal_peripheral_lower_lobes(const Subject& s) {
  const auto& g = s.image.geometry;
  std::vector<std::uint8_t> region(g.voxel_count(), 0);
  for (Lobe lobe : {Lobe::RLL, Lobe::LLL}) {
    // Median height of the lobe (along -gravity of the upright body: +z superior).
    std::vector<double> z;
    for (int k = 0; k < g.size[2]; ++k)
      for (int j = 0; j < g.size[1]; ++j)
        for (int i = 0; i < g.size[0]; ++i)
          if (s.image.labels[g.index(i, j, k)] == std::uint8_t(lobe)) z.push_back(g.position(i, j, k).z);
    if (z.empty()) continue;
    std::nth_element(z.begin(), z.begin() + std::ptrdiff_t(z.size() / 2), z.end());
    const double z_median = z[z.size() / 2];
    for (int k = 0; k < g.size[2]; ++k)
      for (int j = 0; j < g.size[1]; ++j)
        for (int i = 0; i < g.size[0]; ++i) {
          const auto v = g.index(i, j, k);
          if (s.image.labels[v] == std::uint8_t(lobe) && s.shells[v] >= 6 && g.position(i, j, k).z <= z_median) region[v] = 1;
        }
  }
  return region;
}

}  // namespace

Subject build_subject(const SubjectOptions& opts) {
  opts.validate();
  Subject s;
  s.name = opts.name;
  switch (opts.source) {
    case SubjectSource::Synthetic:
      s.image = make_synthetic_lungs(opts.synthetic);
      break;
    case SubjectSource::LabelImage: {
      const auto path = resolve(opts.label_image, opts.case_dir);
      std::map<std::string, int> labels;
      for (int l = 0; l < kLobeCount; ++l) labels[std::string(kLobeNames[l])] = opts.label_map[l];
      s.image = read_label_image(path, labels);
      s.sources.push_back(path);
      break;
    }
    case SubjectSource::Surfaces: {
      std::array<TriangleMesh, 5> meshes;
      std::array<std::string, 5> paths;
      for (int l = 0; l < 5; ++l) {
        paths[l] = resolve(opts.lobe_surfaces[l], opts.case_dir);
        meshes[l] = read_stl(paths[l], opts.surface_unit);
        s.sources.push_back(paths[l]);
      }
      s.image.geometry = grid_around(meshes, opts.surface_voxel_size);
      s.image.labels.assign(s.image.geometry.voxel_count(), 0);
      for (int l = 0; l < 5; ++l) voxelise(meshes[l], s.image.geometry, std::uint8_t(l + 1), s.image.labels);
      break;
    }
  }
  auto& img = s.image;
  if (!opts.ct_image.empty()) {
    const auto path = resolve(opts.ct_image, opts.case_dir);
    const auto hu = read_scalar_image_on_grid(path, img.geometry);
    img.gas_fraction.resize(hu.size());
    for (std::size_t v = 0; v < hu.size(); ++v) {
      LD_CHECK_INPUT(std::isfinite(hu[v]), "{}: voxel {} has a non-finite Hounsfield value", path, v);
      img.gas_fraction[v] = float(gas_fraction_from_hu(hu[v]));
    }
    s.sources.push_back(path);
  }
  if (!opts.region_mask.empty()) {
    const auto path = resolve(opts.region_mask, opts.case_dir);
    const auto mask = read_scalar_image_on_grid(path, img.geometry);
    s.region.resize(mask.size());
    for (std::size_t v = 0; v < mask.size(); ++v) s.region[v] = mask[v] != 0 ? 1 : 0;
    s.sources.push_back(path);
  }
  std::array<std::size_t, 5> count{};
  for (auto lab : img.labels)
    if (is_lobe_label(lab)) ++count[lab - 1];
  for (int l = 0; l < 5; ++l)
    LD_CHECK_INPUT(count[l] > 0, "{}: lobe {} has no voxels (check the label map / surface)",
                   s.sources.empty() ? std::string("synthetic subject") : s.sources.front(), kLobeNames[l]);
  s.gravity = opts.posture == Posture::Upright ? Vec3{0, 0, -constants::kGravity} : Vec3{0, constants::kGravity, 0};
  finish_subject(s);
  if (s.region.empty() && opts.builtin_region == BuiltinRegion::BasalPeripheralLowerLobes)
    s.region = basal_peripheral_lower_lobes(s);
  return s;
}

}  // namespace lungdose::geometry
