#include "geometry/shells.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "geometry/lobe.hpp"
#include "geometry/subject.hpp"

namespace lungdose::geometry {

namespace {

struct LungVoxels {
  std::size_t count = 0;
  Vec3 sum{};
  std::array<int, 3> lo{std::numeric_limits<int>::max(), std::numeric_limits<int>::max(),
                        std::numeric_limits<int>::max()};
  std::array<int, 3> hi{-1, -1, -1};
  void add(int i, int j, int k, const Vec3& p) {
    ++count;
    sum += p;
    const int c[3] = {i, j, k};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
  }
  Vec3 centroid() const { return sum / double(count); }
};

/// atan(x) for |x| <= 1 within 1e-5 rad (Abramowitz & Stegun 1964, 4.4.49): on a cube map face of
/// 160 texels that is 1e-3 texel, and much cheaper than the library's atan in the per-voxel lookup.
inline double atan_unit(double x) {
  const double x2 = x * x;
  return x * (0.9998660 + x2 * (-0.3302995 + x2 * (0.1801410 + x2 * (-0.0851330 + x2 * 0.0208351))));
}

/// Nearest integer of x for |x| < 2^20, without a library call (lround is one).
inline int round_index(double x) { return int(x + 0.5 + 1048576.0) - 1048576; }

double min_spacing(const ImageGeometry& g) { return std::min({g.spacing.x, g.spacing.y, g.spacing.z}); }
double max_spacing(const ImageGeometry& g) { return std::max({g.spacing.x, g.spacing.y, g.spacing.z}); }

// ---- equal-angle cube map of directions ---------------------------------------------------------
// Face f = 2 * axis + (negative ? 1 : 0); on a face the direction is (+-1 along axis, tan(a), tan(b)) on
// the two other axes (axis + 1, axis + 2) with a, b in [-pi/4, pi/4]: cells of nearly equal solid angle.
struct CubeMap {
  int n = 0;                  // texels per face edge
  std::vector<double> value;  // 6 n n, index (f * n + t) * n + s

  Vec3 texel_direction(int f, int s, int t) const {
    const int axis = f / 2;
    const double a = std::tan(((s + 0.5) / n * 2 - 1) * std::numbers::pi / 4);
    const double b = std::tan(((t + 0.5) / n * 2 - 1) * std::numbers::pi / 4);
    Vec3 d;
    d[axis] = (f % 2) ? -1.0 : 1.0;
    d[(axis + 1) % 3] = a;
    d[(axis + 2) % 3] = b;
    return normalized(d);
  }

  /// Bilinear interpolation over the texels whose value is > 0 (rays that met the lung).
  double lookup(const Vec3& d) const {
    const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
    const int axis = (ax >= ay && ax >= az) ? 0 : (ay >= az ? 1 : 2);
    const double m = std::abs(d[axis]);
    const int f = 2 * axis + (d[axis] < 0 ? 1 : 0);
    const double u = atan_unit(d[(axis + 1) % 3] / m) * (4 / std::numbers::pi);  // [-1, 1]
    const double v = atan_unit(d[(axis + 2) % 3] / m) * (4 / std::numbers::pi);
    const double x = std::clamp((u + 1) * 0.5 * n - 0.5, 0.0, double(n - 1));
    const double y = std::clamp((v + 1) * 0.5 * n - 0.5, 0.0, double(n - 1));
    const int s0 = std::min(int(x), n - 2), t0 = std::min(int(y), n - 2);  // n >= 2
    const double fx = x - s0, fy = y - t0;
    double wsum = 0, vsum = 0;
    for (int dt = 0; dt < 2; ++dt)
      for (int ds = 0; ds < 2; ++ds) {
        const double w = (ds ? fx : 1 - fx) * (dt ? fy : 1 - fy);
        const double r = value[(std::size_t(f) * n + std::min(t0 + dt, n - 1)) * n + std::min(s0 + ds, n - 1)];
        if (r > 0 && w > 0) wsum += w, vsum += w * r;
      }
    return wsum > 0 ? vsum / wsum : 0.0;
  }
};

}  // namespace

std::array<Vec3, 2> find_hila(const LabelImage& image) {
  const ImageGeometry& g = image.geometry;
  LD_ASSERT(image.labels.size() == g.voxel_count(), "labels {} != voxels {}", image.labels.size(), g.voxel_count());
  std::array<LungVoxels, 2> lung;
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i) {
        const std::uint8_t l = image.labels[g.index(i, j, k)];
        if (!is_lobe_label(l)) continue;
        lung[int(side_of(Lobe(l)))].add(i, j, k, g.position(i, j, k));
      }
  for (int s = 0; s < 2; ++s)
    if (lung[s].count == 0) throw InputError(fmt::format("label image has no voxels of the {} lung", kSideNames[s]));
  const Vec3 c[2] = {lung[0].centroid(), lung[1].centroid()};
  // Medial = towards the other lung along x (LPS: the right lung lies at -x, so its medial side is +x).
  const double medial[2] = {c[1].x >= c[0].x ? 1.0 : -1.0, c[1].x >= c[0].x ? -1.0 : 1.0};

  std::array<Vec3, 2> hila;
  for (int s = 0; s < 2; ++s) {
    // Lung voxels on the line through the centroid along x (within a tolerance that grows until the
    // line meets the lung); the medial-most of them is the hilum's surface point.
    const int side_lo = s == 0 ? 1 : 4, side_hi = s == 0 ? 3 : 5;
    double tol = 0.5 * max_spacing(g);
    bool found = false;
    Vec3 best;
    for (int attempt = 0; attempt < 40 && !found; ++attempt, tol *= 1.5) {
      double best_x = -std::numeric_limits<double>::infinity();
      for (int k = lung[s].lo[2]; k <= lung[s].hi[2]; ++k)
        for (int j = lung[s].lo[1]; j <= lung[s].hi[1]; ++j)
          for (int i = lung[s].lo[0]; i <= lung[s].hi[0]; ++i) {
            const std::uint8_t l = image.labels[g.index(i, j, k)];
            if (l < side_lo || l > side_hi) continue;
            const Vec3 p = g.position(i, j, k);
            if (std::abs(p.z - c[s].z) > tol || std::abs(p.y - c[s].y) > tol) continue;
            if (medial[s] * p.x > best_x) {
              best_x = medial[s] * p.x, best = p, found = true;
            }
          }
    }
    LD_ASSERT(found, "no hilum candidate for the {} lung", kSideNames[s]);
    // Pull one voxel edge laterally so that the point lies inside, not on the lung surface.
    const Vec3 pulled = best - Vec3{medial[s] * max_spacing(g), 0, 0};
    const std::uint8_t l = image.label_at(pulled);
    hila[s] = (l >= side_lo && l <= side_hi) ? pulled : best;
  }
  return hila;
}

std::vector<std::uint8_t> compute_shells(const ImageGeometry& grid, const std::vector<std::int8_t>& side_of_voxel,
                                         const std::array<Vec3, 2>& hila) {
  LD_ASSERT(side_of_voxel.size() == grid.voxel_count(), "side_of_voxel {} != voxels {}", side_of_voxel.size(),
            grid.voxel_count());
  std::vector<std::uint8_t> shells(grid.voxel_count(), 0);
  const int ni = grid.size[0], nj = grid.size[1], nk = grid.size[2];
  std::array<LungVoxels, 2> lung;
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        const int s = side_of_voxel[grid.index(i, j, k)];
        if (s == 0 || s == 1) lung[s].add(i, j, k, {});
      }
  const double h_step = 0.5 * min_spacing(grid);  // march step along a ray [m]

  for (int s = 0; s < 2; ++s) {
    if (lung[s].count == 0) continue;
    const Vec3 h = hila[s];
    const Vec3 hc = grid.continuous_index(h);
    // Farthest corner of the lung's bounding box from the hilum: sets the angular resolution.
    double r_max = 0;
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 p = grid.position(corner & 1 ? lung[s].hi[0] + 0.5 : lung[s].lo[0] - 0.5,
                                   corner & 2 ? lung[s].hi[1] + 0.5 : lung[s].lo[1] - 0.5,
                                   corner & 4 ? lung[s].hi[2] + 0.5 : lung[s].lo[2] - 0.5);
      r_max = std::max(r_max, norm(p - h));
    }
    CubeMap map;
    // About one voxel of arc at r_max per texel, within [16, 160] texels per face edge (the table
    // dominates the cost: 6 n^2 rays).
    map.n = std::clamp(int(std::ceil(std::numbers::pi / 2 * r_max / min_spacing(grid))), 16, 160);
    map.value.assign(6 * std::size_t(map.n) * map.n, 0.0);
    const int n = map.n;
    const double box_lo[3] = {lung[s].lo[0] - 0.5, lung[s].lo[1] - 0.5, lung[s].lo[2] - 0.5};
    const double box_hi[3] = {lung[s].hi[0] + 0.5, lung[s].hi[1] + 0.5, lung[s].hi[2] + 0.5};
    auto inside = [&](const Vec3& q) {
      const int i = round_index(q.x), j = round_index(q.y), k = round_index(q.z);
      return grid.inside(i, j, k) && side_of_voxel[grid.index(i, j, k)] == s;
    };
    // Coarse occupancy for skipping empty space on the inward march: blocks of kBlock^3 voxels of the
    // lung's bounding box, flagged when the block or one of its 26 neighbours holds a voxel of this lung.
    // From a sample in an unflagged block no voxel of the lung lies within kBlock voxels (along every
    // axis), so the march may jump kBlock voxels at once.
    constexpr int kBlock = 4;
    const int bn[3] = {(lung[s].hi[0] - lung[s].lo[0]) / kBlock + 1, (lung[s].hi[1] - lung[s].lo[1]) / kBlock + 1,
                       (lung[s].hi[2] - lung[s].lo[2]) / kBlock + 1};
    std::vector<std::uint8_t> occupied(std::size_t(bn[0]) * bn[1] * bn[2], 0), near(occupied.size(), 0);
    auto block_index = [&](int a, int b, int c) { return (std::size_t(c) * bn[1] + b) * bn[0] + a; };
    for (int k = lung[s].lo[2]; k <= lung[s].hi[2]; ++k)
      for (int j = lung[s].lo[1]; j <= lung[s].hi[1]; ++j) {
        const std::int8_t* row = &side_of_voxel[grid.index(0, j, k)];
        for (int i = lung[s].lo[0]; i <= lung[s].hi[0]; ++i)
          if (row[i] == s)
            occupied[block_index((i - lung[s].lo[0]) / kBlock, (j - lung[s].lo[1]) / kBlock,
                                 (k - lung[s].lo[2]) / kBlock)] = 1;
      }
    for (int c = 0; c < bn[2]; ++c)
      for (int b = 0; b < bn[1]; ++b)
        for (int a = 0; a < bn[0]; ++a) {
          if (!occupied[block_index(a, b, c)]) continue;
          for (int dc = -1; dc <= 1; ++dc)
            for (int db = -1; db <= 1; ++db)
              for (int da = -1; da <= 1; ++da) {
                const int x = a + da, y = b + db, z = c + dc;
                if (x >= 0 && y >= 0 && z >= 0 && x < bn[0] && y < bn[1] && z < bn[2]) near[block_index(x, y, z)] = 1;
              }
        }
    auto far_from_lung = [&](const Vec3& q) {  // q in index space, inside the lung's box (+- 0.5 voxel)
      const int i = std::clamp(round_index(q.x), lung[s].lo[0], lung[s].hi[0]);
      const int j = std::clamp(round_index(q.y), lung[s].lo[1], lung[s].hi[1]);
      const int k = std::clamp(round_index(q.z), lung[s].lo[2], lung[s].hi[2]);
      return !near[block_index((i - lung[s].lo[0]) / kBlock, (j - lung[s].lo[1]) / kBlock, (k - lung[s].lo[2]) / kBlock)];
    };
    // Trilinear interpolation of the lung indicator (1 at the lung's voxel centres, 0 elsewhere): its
    // 0.5 level is a smooth surface through the middle of the boundary voxels, free of the staircase
    // of the voxel cubes (whose exit distance jitters by up to a voxel between nearby directions).
    auto member = [&](int i, int j, int k) {
      return grid.inside(i, j, k) && side_of_voxel[grid.index(i, j, k)] == s ? 1.0 : 0.0;
    };
    auto indicator = [&](const Vec3& q) {
      const int i = int(std::floor(q.x)), j = int(std::floor(q.y)), k = int(std::floor(q.z));
      const double fx = q.x - i, fy = q.y - j, fz = q.z - k;
      double v = 0;
      for (int c = 0; c < 8; ++c) {
        const int di = c & 1, dj = (c >> 1) & 1, dk = c >> 2;
        const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy) * (dk ? fz : 1 - fz);
        if (w > 0) v += w * member(i + di, j + dj, k + dk);
      }
      return v;
    };

    // r_s per texel: the LAST inside-to-outside transition between h and where the ray leaves the
    // lung's bounding box is the surface (a ray that leaves the lung and re-enters it, e.g. across a
    // notch, belongs to the outermost surface); located on the voxels, then refined on the
    // interpolated indicator.
#pragma omp parallel for schedule(dynamic, 16)
    for (std::int64_t texel = 0; texel < std::int64_t(map.value.size()); ++texel) {
      const int f = int(texel / (std::int64_t(n) * n)), t = int((texel / n) % n), sx = int(texel % n);
      const Vec3 d = map.texel_direction(f, sx, t);
      const Vec3 dc = grid.continuous_index(h + d) - hc;  // index-space displacement per metre
      // Ray parameter where it leaves the box (slab method, index space).
      double t_exit = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        if (dc[a] > 0)
          t_exit = std::min(t_exit, (box_hi[a] - hc[a]) / dc[a]);
        else if (dc[a] < 0)
          t_exit = std::min(t_exit, (box_lo[a] - hc[a]) / dc[a]);
      }
      if (!(t_exit > 0)) continue;
      // The last inside sample of a march from h outwards is the first one met marching back from
      // the box exit towards h: march inwards (few steps, since the surface is mostly near the box).
      double last_in = -1;
      // Index-space length of one metre along the ray (largest component): a jump of kBlock voxels.
      const double per_metre = std::max({std::abs(dc.x), std::abs(dc.y), std::abs(dc.z)});
      const int skip = std::max(1, int((kBlock - 1) / (per_metre * h_step)));
      for (int m = int(std::ceil(t_exit / h_step)); m >= 0; --m) {
        const double tm = m * h_step;
        const Vec3 q = hc + dc * tm;
        if (far_from_lung(q)) {
          m -= skip - 1;  // no lung voxel within kBlock voxels: jump (the loop's --m takes the last step)
          continue;
        }
        if (inside(q)) {
          last_in = tm;
          break;
        }
      }
      if (last_in < 0) continue;  // the ray never meets the lung (hilum outside it)
      // Refine: the last 0.5 crossing of the interpolated indicator within a voxel of the staircase
      // exit, by a fine backward scan and bisection.
      constexpr int kSub = 8;
      const double lo_t = std::max(0.0, last_in - 2 * h_step), hi_t = last_in + 3 * h_step;
      const double sub = (hi_t - lo_t) / kSub;
      double a = -1, b = 0;
      for (int m = kSub - 1; m >= 0; --m)
        if (indicator(hc + dc * (lo_t + m * sub)) >= 0.5) {
          a = lo_t + m * sub, b = a + sub;
          break;
        }
      if (a < 0) a = last_in, b = last_in + h_step;  // (defensive) keep the staircase bracket
      for (int it = 0; it < 6; ++it) {
        const double mid = 0.5 * (a + b);
        (indicator(hc + dc * mid) >= 0.5 ? a : b) = mid;
      }
      map.value[texel] = 0.5 * (a + b);
    }

    // Shell per voxel from its normalised radius rho = |x - h| / r_s(direction).
#pragma omp parallel for schedule(static)
    for (int k = lung[s].lo[2]; k <= lung[s].hi[2]; ++k)
      for (int j = lung[s].lo[1]; j <= lung[s].hi[1]; ++j)
        for (int i = lung[s].lo[0]; i <= lung[s].hi[0]; ++i) {
          const std::size_t v = grid.index(i, j, k);
          if (side_of_voxel[v] != s) continue;
          const Vec3 dx = grid.position(i, j, k) - h;
          const double r = norm(dx);
          int shell = 1;
          if (r > 0) {
            const double rs = map.lookup(dx / r);

            const double x = rs > 0 ? std::ceil(kShellCount * r / rs) : double(kShellCount);
            shell = x >= kShellCount ? kShellCount : int(x);
          }
          shells[v] = std::uint8_t(std::clamp(shell, 1, kShellCount));
        }
  }
  return shells;
}

}  // namespace lungdose::geometry
