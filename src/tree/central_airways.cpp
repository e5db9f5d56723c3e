#include "tree/central_airways.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "core/error.hpp"
#include "core/units.hpp"
#include "tree/airway_tree.hpp"
#include "tree/spatial.hpp"
#include "tree/weibel.hpp"

namespace lungdose::tree {

using namespace lungdose::units;

std::vector<std::int32_t> CentralAirways::child_counts() const {
  std::vector<std::int32_t> n(parent.size(), 0);
  for (std::int32_t p : parent)
    if (p != kNone) ++n[p];
  return n;
}

namespace {

std::string mm(const Vec3& p) {
  return fmt::format("({:.1f}, {:.1f}, {:.1f}) mm", p.x / kMillimetre, p.y / kMillimetre, p.z / kMillimetre);
}

// ================================================================================================
// Template
// ================================================================================================

struct Builder {
  CentralAirways ca;
  std::int32_t add_node(const Vec3& p) {
    ca.node_position.push_back(p);
    return std::int32_t(ca.node_position.size() - 1);
  }
  std::int32_t add_airway(std::int32_t parent, std::int32_t proximal, const Vec3& distal, double radius,
                          std::string name) {
    ca.proximal_node.push_back(proximal);
    ca.distal_node.push_back(add_node(distal));
    ca.parent.push_back(parent);
    ca.radius.push_back(radius);
    ca.name.push_back(std::move(name));
    return std::int32_t(ca.parent.size() - 1);
  }
  std::int32_t add_child(std::int32_t parent, const Vec3& distal, double radius, std::string name) {
    return add_airway(parent, ca.distal_node[parent], distal, radius, std::move(name));
  }
  Vec3 distal(std::int32_t a) const { return ca.node_position[ca.distal_node[a]]; }
};

Vec3 centroid(const std::vector<Vec3>& pts) {
  Vec3 c;
  for (const auto& p : pts) c += p;
  return c / double(pts.size());
}

/// The region point nearest its centroid: a target that lies inside the region even when it is not convex.
Vec3 region_target(const std::vector<Vec3>& pts) {
  const Vec3 c = centroid(pts);
  double best = 1e300;
  Vec3 t = pts.front();
  for (const auto& p : pts) {
    const Vec3 d = p - c;
    const double d2 = dot(d, d);
    if (d2 < best) best = d2, t = p;
  }
  return t;
}

/// Principal axis of a point set (largest eigenvector of the covariance, power iteration).
Vec3 principal_axis(const std::vector<Vec3>& pts) {
  const Vec3 c = centroid(pts);
  double m[3][3] = {};
  for (const auto& p : pts) {
    const Vec3 d = p - c;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] += d[i] * d[j];
  }
  int start = 0;
  for (int i = 1; i < 3; ++i)
    if (m[i][i] > m[start][start]) start = i;
  Vec3 e;
  e[start] = 1;
  for (int it = 0; it < 100; ++it) {
    Vec3 f{m[0][0] * e.x + m[0][1] * e.y + m[0][2] * e.z, m[1][0] * e.x + m[1][1] * e.y + m[1][2] * e.z,
           m[2][0] * e.x + m[2][1] * e.y + m[2][2] * e.z};
    const double n = norm(f);
    if (n == 0) break;
    e = f / n;
  }
  return e;
}

/// Split a region into two parts holding ka/k and kb/k of its voxels, by a plane perpendicular to the
/// principal axis (balanced bisection: equal-volume segments).
void bisect(const std::vector<Vec3>& pts, int k, std::vector<Vec3>& a, std::vector<Vec3>& b, int& ka, int& kb) {
  ka = k / 2;
  kb = k - ka;
  const Vec3 c = centroid(pts), e = principal_axis(pts);
  std::vector<double> proj(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) proj[i] = dot(pts[i] - c, e);
  std::vector<std::int32_t> idx(pts.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = std::int32_t(i);
  std::size_t m = std::size_t(std::llround(double(pts.size()) * ka / k));
  m = std::clamp<std::size_t>(m, 1, pts.size() - 1);
  std::nth_element(idx.begin(), idx.begin() + std::ptrdiff_t(m), idx.end(),
                   [&](std::int32_t i, std::int32_t j) { return proj[i] < proj[j] || (proj[i] == proj[j] && i < j); });
  std::sort(idx.begin(), idx.begin() + std::ptrdiff_t(m));
  std::sort(idx.begin() + std::ptrdiff_t(m), idx.end());
  a.clear();
  b.clear();
  for (std::size_t i = 0; i < m; ++i) a.push_back(pts[idx[i]]);
  for (std::size_t i = m; i < idx.size(); ++i) b.push_back(pts[idx[i]]);
}

struct TemplateContext {
  const geometry::Subject& subject;
  double step;  // marching step for the inside-lobe search [m]
};

/// Add an airway from the end of `parent` toward `region`, then (k > 1) bisect the region and recurse.
/// Segmental bronchi (k == 1) end inside `lobe`.
void add_branch(Builder& b, const TemplateContext& ctx, std::int32_t parent, const std::vector<Vec3>& region, int k,
                int gen, std::uint8_t lobe, const std::string& name, int& segment_no) {
  LD_ASSERT(!region.empty() && k >= 1, "empty template region for {}", name);
  if (int(region.size()) < k) k = int(region.size());
  const Vec3 P = b.distal(parent);
  const Vec3 T = region_target(region);
  const Vec3 w = T - P;
  const double d = norm(w);
  // A lobe of a handful of voxels can put the target on the start point: the input is too coarse.
  LD_CHECK_INPUT(d > 0,
                 "subject '{}': the central airway template cannot be fitted: the target of the {} coincides with its start, because "
                 "the lobe has only {} voxel centre(s) there; use a label image or surfaces with finer voxels",
                 ctx.subject.name, name, region.size());
  double len = std::clamp(weibel_length(gen), 0.3 * d, 0.6 * d);
  if (k == 1 && lobe != 0) {
    // March toward the target (a lobe voxel centre) until the end lies in the lobe.
    while (len < d && ctx.subject.image.label_at(P + w * (len / d)) != lobe) len = std::min(d, len + ctx.step);
  }
  const double radius = std::min(b.ca.radius[parent], 0.5 * weibel_diameter(gen));
  const std::string nm =
      k == 1 && lobe != 0 ? fmt::format("{}/{}", geometry::kLobeNames[lobe - 1], ++segment_no) : name;
  const std::int32_t id = b.add_child(parent, P + w * (len / d), radius, nm);
  if (k == 1) return;
  std::vector<Vec3> ra, rb;
  int ka = 0, kb = 0;
  bisect(region, k, ra, rb, ka, kb);
  const std::string trunk = fmt::format("{} trunk", geometry::kLobeNames[lobe - 1]);
  add_branch(b, ctx, id, ra, ka, gen + 1, lobe, trunk, segment_no);
  add_branch(b, ctx, id, rb, kb, gen + 1, lobe, trunk, segment_no);
}

/// Least-squares carina: lengths and tracheal-axis angles of the two main bronchi (carina -> hilum)
/// against the template. Deterministic nested grid search in the frontal plane through the hila.
Vec3 fit_carina(const Vec3& hr, const Vec3& hl, const TreeOptions& o) {
  const double y = 0.5 * (hr.y + hl.y);
  const double kAngleScale = 15 * kDegree;  // 15 deg of angle error weighs like 100 % of length error
  auto cost = [&](double x, double z) {
    const Vec3 c{x, y, z};
    double f = 0;
    const Vec3 h[2] = {hr, hl};
    const double L[2] = {o.right_main_length, o.left_main_length}, A[2] = {o.right_main_angle, o.left_main_angle};
    for (int s = 0; s < 2; ++s) {
      const Vec3 v = h[s] - c;
      const double len = norm(v);
      const double ang = std::acos(std::clamp(-v.z / len, -1.0, 1.0));
      f += std::pow((len - L[s]) / L[s], 2) + std::pow((ang - A[s]) / kAngleScale, 2);
    }
    return f;
  };
  double x0 = std::min(hr.x, hl.x), x1 = std::max(hr.x, hl.x);
  const double zlo = std::max(hr.z, hl.z) + 1e-3;
  double z0 = zlo, z1 = zlo + 0.25;
  double bx = 0.5 * (x0 + x1), bz = z0, best = 1e300;
  constexpr int kN = 40;
  for (int level = 0; level < 4; ++level) {
    for (int i = 0; i <= kN; ++i)
      for (int j = 0; j <= kN; ++j) {
        const double x = x0 + (x1 - x0) * i / kN, z = z0 + (z1 - z0) * j / kN;
        const double f = cost(x, z);
        if (f < best) best = f, bx = x, bz = z;
      }
    const double dx = 2 * (x1 - x0) / kN, dz = 2 * (z1 - z0) / kN;
    x0 = std::max(std::min(hr.x, hl.x), bx - dx), x1 = std::min(std::max(hr.x, hl.x), bx + dx);
    z0 = std::max(zlo, bz - dz), z1 = bz + dz;
  }
  return {bx, y, bz};
}

}  // namespace

CentralAirways fit_central_airways(const geometry::Subject& s, const TreeOptions& o, TemplateFit* fit) {
  const auto lv = detail::collect_lobe_voxels(s.image);
  std::array<std::vector<Vec3>, 5> pts;
  for (int l = 0; l < 5; ++l) {
    LD_CHECK_INPUT(!lv.voxels[l].empty(), "subject '{}': the {} has no voxels; every lobe needs at least one", s.name,
                   geometry::kLobeNames[l]);
    pts[l].reserve(lv.voxels[l].size());
    for (std::int32_t v : lv.voxels[l]) pts[l].push_back(detail::voxel_centre(s.image.geometry, std::size_t(v)));
  }
  const auto& g = s.image.geometry;
  const TemplateContext ctx{s, 0.5 * std::min({g.spacing.x, g.spacing.y, g.spacing.z})};
  const Vec3 hr = s.hilum[0], hl = s.hilum[1];
  const Vec3 carina = fit_carina(hr, hl, o);

  Builder b;
  b.ca.source = "template";
  const std::int32_t top = b.add_node(carina + Vec3{0, 0, o.trachea_length});
  const std::int32_t trachea = b.add_airway(kNone, top, carina, 0.5 * o.trachea_diameter, "trachea");
  const std::int32_t rmb = b.add_child(trachea, hr, 0.5 * o.right_main_diameter, "right main bronchus");
  const std::int32_t lmb = b.add_child(trachea, hl, 0.5 * o.left_main_diameter, "left main bronchus");
  int seg = 0;
  using geometry::Lobe;
  using geometry::lobe_index;
  auto lobe_code = [](Lobe l) { return std::uint8_t(l); };
  // Right lung: RUL bronchus and bronchus intermedius (generation 2), then RML and RLL (generation 3).
  seg = 0;
  add_branch(b, ctx, rmb, pts[lobe_index(Lobe::RUL)], o.segments[0], 2, lobe_code(Lobe::RUL), "RUL bronchus", seg);
  {
    std::vector<Vec3> lower(pts[lobe_index(Lobe::RML)]);
    lower.insert(lower.end(), pts[lobe_index(Lobe::RLL)].begin(), pts[lobe_index(Lobe::RLL)].end());
    const Vec3 P = b.distal(rmb), T = region_target(lower);
    const double d = norm(T - P);
    LD_CHECK_INPUT(d > 0,
                   "subject '{}': the central airway template cannot be fitted: the bronchus intermedius has no length, because the "
                   "RML and RLL have only {} voxel centre(s); use a label image or surfaces with finer voxels",
                   ctx.subject.name, lower.size());
    const double len = std::clamp(weibel_length(2), 0.3 * d, 0.6 * d);
    const std::int32_t bi = b.add_child(rmb, P + (T - P) * (len / d),
                                        std::min(b.ca.radius[rmb], 0.5 * weibel_diameter(2)), "bronchus intermedius");
    seg = 0;
    add_branch(b, ctx, bi, pts[lobe_index(Lobe::RML)], o.segments[1], 3, lobe_code(Lobe::RML), "RML bronchus", seg);
    seg = 0;
    add_branch(b, ctx, bi, pts[lobe_index(Lobe::RLL)], o.segments[2], 3, lobe_code(Lobe::RLL), "RLL bronchus", seg);
  }
  // Left lung: LUL and LLL bronchi (generation 2).
  seg = 0;
  add_branch(b, ctx, lmb, pts[lobe_index(Lobe::LUL)], o.segments[3], 2, lobe_code(Lobe::LUL), "LUL bronchus", seg);
  seg = 0;
  add_branch(b, ctx, lmb, pts[lobe_index(Lobe::LLL)], o.segments[4], 2, lobe_code(Lobe::LLL), "LLL bronchus", seg);

  if (fit) {
    fit->carina = carina;
    const Vec3 down{0, 0, -1};
    fit->right_main_length = norm(hr - carina);
    fit->right_main_angle = std::acos(std::clamp(dot(normalized(hr - carina), down), -1.0, 1.0));
    fit->left_main_length = norm(hl - carina);
    fit->left_main_angle = std::acos(std::clamp(dot(normalized(hl - carina), down), -1.0, 1.0));
  }
  assign_central_lobes(b.ca, s);
  return std::move(b.ca);
}

void assign_central_lobes(CentralAirways& ca, const geometry::Subject& s) {
  const std::int32_t n = ca.airway_count();
  const auto kids = ca.child_counts();
  ca.lobe.assign(n, 0);
  // 255 = "no terminal seen yet", 0 = mixed.
  std::vector<std::uint8_t> below(n, 255);
  std::array<int, 5> per_lobe{};
  for (std::int32_t a = n - 1; a >= 0; --a) {
    if (kids[a] == 0) {
      const Vec3 p = ca.node_position[ca.distal_node[a]];
      const std::uint8_t l = s.image.label_at(p);
      LD_CHECK_INPUT(
          geometry::is_lobe_label(l),
          "{}: terminal airway {} ('{}') ends at {}, outside the lungs; every terminal central airway must end "
          "inside a lobe (check the length unit, tree.central_airways_unit_mm, and that coordinates are LPS "
          "like the lobe image)",
          ca.source, a, ca.name[a], mm(p));
      below[a] = l;
      ++per_lobe[l - 1];
    }
    ca.lobe[a] = below[a] == 255 ? 0 : below[a];
    const std::int32_t p = ca.parent[a];
    if (p != kNone) below[p] = below[p] == 255 ? below[a] : (below[p] == below[a] ? below[p] : 0);
  }
  for (int l = 0; l < 5; ++l)
    LD_CHECK_INPUT(per_lobe[l] > 0, "{}: no central airway ends in the {}; every lobe needs at least one to grow from",
                   ca.source, geometry::kLobeNames[l]);
}

nlohmann::json central_airways_to_json(const CentralAirways& ca) {
  nlohmann::json j;
  j["format"] = "lungdose-centrelines";
  j["version"] = 1;
  j["length_unit"] = "mm";
  j["root"] = ca.proximal_node.empty() ? 0 : ca.proximal_node[0];
  auto& nodes = j["nodes"] = nlohmann::json::array();
  for (std::size_t i = 0; i < ca.node_position.size(); ++i) {
    const Vec3 p = ca.node_position[i] / kMillimetre;
    nodes.push_back({{"id", i}, {"position", {p.x, p.y, p.z}}});
  }
  auto& edges = j["edges"] = nlohmann::json::array();
  for (std::int32_t a = 0; a < ca.airway_count(); ++a)
    edges.push_back({{"from", ca.proximal_node[a]},
                     {"to", ca.distal_node[a]},
                     {"radius", ca.radius[a] / kMillimetre},
                     {"name", a < std::int32_t(ca.name.size()) ? ca.name[a] : std::string()}});
  return j;
}

// ================================================================================================
// Import
// ================================================================================================

namespace {

/// An undirected centreline graph as read from a file, coordinates already in metres.
struct Graph {
  std::vector<Vec3> nodes;
  std::vector<std::string> node_label;  ///< for messages ("nodes[3] (id 7)", "point 12")
  struct Edge {
    std::int32_t a, b;
    double radius;  ///< [m]
    std::string name, label;
  };
  std::vector<Edge> edges;
  std::int32_t root = -1;  ///< given root node, or -1
  bool unused_nodes_are_errors = false;
};

CentralAirways graph_to_airways(const Graph& g, const std::string& file) {
  const std::int32_t nn = std::int32_t(g.nodes.size());
  LD_CHECK_INPUT(!g.edges.empty(), "{}: no edges (lines): nothing to import", file);
  std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> adj(nn);  // (edge, other node)
  for (std::int32_t e = 0; e < std::int32_t(g.edges.size()); ++e) {
    const auto& E = g.edges[e];
    LD_CHECK_INPUT(E.a != E.b, "{}: {} joins node {} to itself", file, E.label, g.node_label[E.a]);
    LD_CHECK_INPUT(norm(g.nodes[E.a] - g.nodes[E.b]) > 0, "{}: {} has zero length ({} and {} coincide at {})", file,
                   E.label, g.node_label[E.a], g.node_label[E.b], mm(g.nodes[E.a]));
    LD_CHECK_INPUT(std::isfinite(E.radius) && E.radius > 0, "{}: {}.radius = {:g} mm: a radius must be > 0", file,
                   E.label, E.radius / kMillimetre);
    adj[E.a].push_back({e, E.b});
    adj[E.b].push_back({e, E.a});
  }
  for (std::int32_t v = 0; v < nn; ++v)
    LD_CHECK_INPUT(adj[v].size() <= 100, "{}: {} joins {} edges; at most 100 airways may meet at a node", file,
                   g.node_label[v], adj[v].size());
  if (g.unused_nodes_are_errors)
    for (std::int32_t v = 0; v < nn; ++v)
      LD_CHECK_INPUT(!adj[v].empty(), "{}: {} belongs to no edge (a disconnected centreline graph)", file,
                     g.node_label[v]);
  std::int32_t root = g.root;
  if (root >= 0) {
    LD_CHECK_INPUT(adj[root].size() == 1,
                   "{}: root = {} has {} edges; the root must be the open end of the trachea (one edge)", file,
                   g.node_label[root], adj[root].size());
  } else {
    // The open end with the widest edge (the trachea), ties to the most superior.
    double best_r = -1, best_z = -1e300;
    for (std::int32_t v = 0; v < nn; ++v) {
      if (adj[v].size() != 1) continue;
      const double r = g.edges[adj[v][0].first].radius, z = g.nodes[v].z;
      if (r > best_r || (r == best_r && z > best_z)) best_r = r, best_z = z, root = v;
    }
    LD_CHECK_INPUT(root >= 0, "{}: no open end (node with one edge) to start from: the centrelines contain a cycle",
                   file);
  }
  // Orient the edges away from the root (breadth-first); detect cycles and parts not connected to it.
  std::vector<std::int32_t> parent_edge(nn, -2), edge_parent(g.edges.size(), -1);
  std::vector<std::int32_t> order{root};
  parent_edge[root] = -1;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::int32_t u = order[i];
    for (const auto& [e, v] : adj[u]) {
      if (e == parent_edge[u]) continue;
      LD_CHECK_INPUT(parent_edge[v] == -2, "{}: {} closes a cycle at {} {}; centrelines must form a tree", file,
                     g.edges[e].label, g.node_label[v], mm(g.nodes[v]));
      parent_edge[v] = e;
      edge_parent[e] = parent_edge[u];
      order.push_back(v);
    }
  }
  for (std::int32_t e = 0; e < std::int32_t(g.edges.size()); ++e)
    LD_CHECK_INPUT(parent_edge[g.edges[e].a] != -2,
                   "{}: {} at {} is not connected to the root at {} (a disconnected centreline graph)", file,
                   g.edges[e].label, mm(g.nodes[g.edges[e].a]), mm(g.nodes[root]));
  for (std::int32_t e = 0; e < std::int32_t(g.edges.size()); ++e) {
    const std::int32_t p = edge_parent[e];
    if (p < 0) continue;  // an edge at the root
    LD_CHECK_INPUT(
        g.edges[e].radius <= g.edges[p].radius * (1 + 1e-6),
        "{}: {}.radius = {:g} mm is larger than its parent {}.radius = {:g} mm; radii must not increase down "
        "the tree",
        file, g.edges[e].label, g.edges[e].radius / kMillimetre, g.edges[p].label, g.edges[p].radius / kMillimetre);
  }
  // Merge chains of degree-2 nodes into one straight airway between branch points.
  CentralAirways ca;
  ca.source = file;
  std::vector<std::int32_t> out_node(nn, -1);
  auto node_id = [&](std::int32_t v) {
    if (out_node[v] < 0) {
      out_node[v] = std::int32_t(ca.node_position.size());
      ca.node_position.push_back(g.nodes[v]);
    }
    return out_node[v];
  };
  struct Pending {
    std::int32_t start, edge, parent;
  };
  std::deque<Pending> queue{{root, adj[root][0].first, kNone}};
  while (!queue.empty()) {
    const Pending p = queue.front();
    queue.pop_front();
    std::int32_t prev = p.start, e = p.edge;
    double len_sum = 0, rlen_sum = 0;
    std::int32_t cur;
    for (;;) {
      const auto& E = g.edges[e];
      cur = E.a == prev ? E.b : E.a;
      const double len = norm(g.nodes[cur] - g.nodes[prev]);
      len_sum += len;
      rlen_sum += len * E.radius;
      if (adj[cur].size() != 2) break;
      const std::int32_t next = adj[cur][0].first == e ? adj[cur][1].first : adj[cur][0].first;
      prev = cur;
      e = next;
    }
    const std::int32_t id = ca.airway_count();
    ca.proximal_node.push_back(node_id(p.start));
    ca.distal_node.push_back(node_id(cur));
    ca.parent.push_back(p.parent);
    ca.radius.push_back(rlen_sum / len_sum);
    ca.name.push_back(g.edges[p.edge].name);
    LD_CHECK_INPUT(norm(g.nodes[cur] - g.nodes[p.start]) > 0, "{}: the airway starting with {} ends where it starts",
                   file, g.edges[p.edge].label);
    for (const auto& [ce, v] : adj[cur])
      if (ce != e) queue.push_back({cur, ce, id});
  }
  // The merged radius of a child may exceed a parent's merged radius only if edge radii increased.
  for (std::int32_t a = 1; a < ca.airway_count(); ++a) ca.radius[a] = std::min(ca.radius[a], ca.radius[ca.parent[a]]);
  return ca;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  LD_CHECK_INPUT(in.good(), "{}: cannot open the central airway file", path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---------- JSON ----------

Graph parse_json(const std::string& path, double default_unit) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: not valid JSON: {}", path, e.what()));
  }
  LD_CHECK_INPUT(j.is_object(), "{}: expected a JSON object with \"nodes\" and \"edges\"", path);
  if (j.contains("version"))
    LD_CHECK_INPUT(j["version"].is_number_integer() && j["version"].get<int>() == 1,
                   "{}: version = {}: only version 1 is known", path, j["version"].dump());
  double unit = default_unit;
  if (j.contains("length_unit")) {
    static const std::map<std::string, double> units{{"m", 1.0}, {"cm", 1e-2}, {"mm", 1e-3}, {"um", 1e-6}};
    const auto& u = j["length_unit"];
    LD_CHECK_INPUT(u.is_string() && units.count(u.get<std::string>()),
                   "{}: length_unit = {}: expected one of \"m\", \"cm\", \"mm\", \"um\"", path, u.dump());
    unit = units.at(u.get<std::string>());
  }
  LD_CHECK_INPUT(j.contains("nodes") && j["nodes"].is_array(), "{}: nodes: missing or not an array", path);
  LD_CHECK_INPUT(j.contains("edges") && j["edges"].is_array(), "{}: edges: missing or not an array", path);
  Graph g;
  g.unused_nodes_are_errors = true;
  std::unordered_map<std::int64_t, std::int32_t> index_of;
  std::vector<double> node_radius;
  const auto& nodes = j["nodes"];
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto& n = nodes[i];
    LD_CHECK_INPUT(n.is_object(), "{}: nodes[{}]: expected an object with \"id\" and \"position\"", path, i);
    LD_CHECK_INPUT(n.contains("id") && n["id"].is_number_integer(), "{}: nodes[{}].id: missing or not an integer", path,
                   i);
    const auto id = n["id"].get<std::int64_t>();
    LD_CHECK_INPUT(!index_of.count(id), "{}: nodes[{}].id = {}: duplicate node id", path, i, id);
    const bool pos_ok =
        n.contains("position") && n["position"].is_array() && n["position"].size() == 3 &&
        std::all_of(n["position"].begin(), n["position"].end(), [](const auto& x) { return x.is_number(); });
    LD_CHECK_INPUT(pos_ok, "{}: nodes[{}].position: expected an array of 3 numbers", path, i);
    const Vec3 p{n["position"][0].get<double>(), n["position"][1].get<double>(), n["position"][2].get<double>()};
    LD_CHECK_INPUT(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z),
                   "{}: nodes[{}].position is not finite", path, i);
    double r = std::nan("");
    if (n.contains("radius")) {
      LD_CHECK_INPUT(n["radius"].is_number(), "{}: nodes[{}].radius: expected a number", path, i);
      r = n["radius"].get<double>() * unit;
    }
    index_of[id] = std::int32_t(g.nodes.size());
    g.nodes.push_back(p * unit);
    g.node_label.push_back(fmt::format("nodes[{}] (id {})", i, id));
    node_radius.push_back(r);
  }
  const auto& edges = j["edges"];
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const auto& e = edges[i];
    LD_CHECK_INPUT(e.is_object(), "{}: edges[{}]: expected an object with \"from\", \"to\" and \"radius\"", path, i);
    std::int32_t ends[2];
    const char* keys[2] = {"from", "to"};
    for (int k = 0; k < 2; ++k) {
      LD_CHECK_INPUT(e.contains(keys[k]) && e[keys[k]].is_number_integer(),
                     "{}: edges[{}].{}: missing or not an integer node id", path, i, keys[k]);
      const auto id = e[keys[k]].get<std::int64_t>();
      LD_CHECK_INPUT(index_of.count(id), "{}: edges[{}].{} = {}: no node has this id", path, i, keys[k], id);
      ends[k] = index_of[id];
    }
    double r;
    if (e.contains("radius")) {
      LD_CHECK_INPUT(e["radius"].is_number(), "{}: edges[{}].radius: expected a number", path, i);
      r = e["radius"].get<double>() * unit;
    } else {
      LD_CHECK_INPUT(!std::isnan(node_radius[ends[0]]) && !std::isnan(node_radius[ends[1]]),
                     "{}: edges[{}].radius: missing (give it on the edge, or on both of its nodes)", path, i);
      r = 0.5 * (node_radius[ends[0]] + node_radius[ends[1]]);
    }
    std::string name;
    if (e.contains("name")) {
      LD_CHECK_INPUT(e["name"].is_string(), "{}: edges[{}].name: expected a string", path, i);
      name = e["name"].get<std::string>();
    }
    g.edges.push_back({ends[0], ends[1], r, name, fmt::format("edges[{}]", i)});
  }
  if (j.contains("root")) {
    LD_CHECK_INPUT(j["root"].is_number_integer() && index_of.count(j["root"].get<std::int64_t>()),
                   "{}: root = {}: expected the id of a node", path, j["root"].dump());
    g.root = index_of[j["root"].get<std::int64_t>()];
  }
  return g;
}

// ---------- VTK XML (minimal reader) ----------

struct XmlTag {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::size_t begin = 0, end = 0;  // '<' and one past '>'
  bool closing = false, self_closing = false;
};

/// Next element tag at or after pos (skips declarations, comments); nullopt when none.
std::optional<XmlTag> next_tag(const std::string& s, std::size_t pos) {
  for (;;) {
    const std::size_t lt = s.find('<', pos);
    if (lt == std::string::npos) return std::nullopt;
    if (s.compare(lt, 4, "<!--") == 0) {
      const std::size_t e = s.find("-->", lt);
      if (e == std::string::npos) return std::nullopt;
      pos = e + 3;
      continue;
    }
    if (s.compare(lt, 2, "<?") == 0 || s.compare(lt, 2, "<!") == 0) {
      pos = s.find('>', lt);
      if (pos == std::string::npos) return std::nullopt;
      continue;
    }
    const std::size_t gt = s.find('>', lt);
    if (gt == std::string::npos) return std::nullopt;
    XmlTag t;
    t.begin = lt;
    t.end = gt + 1;
    std::size_t i = lt + 1;
    if (s[i] == '/') t.closing = true, ++i;
    const std::size_t name_end = s.find_first_of(" \t\r\n/>", i);
    t.name = s.substr(i, name_end - i);
    t.self_closing = s[gt - 1] == '/';
    // Attributes: name="value" or name='value'.
    i = name_end;
    while (i < gt) {
      while (i < gt && (std::isspace(static_cast<unsigned char>(s[i])) || s[i] == '/')) ++i;
      if (i >= gt) break;
      const std::size_t eq = s.find('=', i);
      if (eq == std::string::npos || eq > gt) break;
      std::string key = s.substr(i, eq - i);
      while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
      std::size_t q = eq + 1;
      while (q < gt && std::isspace(static_cast<unsigned char>(s[q]))) ++q;
      if (q >= gt || (s[q] != '"' && s[q] != '\'')) break;
      const std::size_t qe = s.find(s[q], q + 1);
      if (qe == std::string::npos || qe > gt) break;
      t.attrs[key] = s.substr(q + 1, qe - q - 1);
      i = qe + 1;
    }
    return t;
  }
}

/// Content [begin, end) of the first element `name` inside [from, to); nullopt when absent.
struct XmlElement {
  XmlTag tag;
  std::size_t content_begin = 0, content_end = 0;
};
std::optional<XmlElement> find_element(const std::string& s, const std::string& name, std::size_t from,
                                       std::size_t to) {
  std::size_t pos = from;
  while (auto t = next_tag(s, pos)) {
    if (t->begin >= to) return std::nullopt;
    pos = t->end;
    if (t->closing || t->name != name) continue;
    XmlElement e{*t, t->end, t->end};
    if (t->self_closing) return e;
    const std::size_t close = s.find("</" + name, t->end);
    if (close == std::string::npos || close > to) return std::nullopt;
    e.content_end = close;
    return e;
  }
  return std::nullopt;
}
std::vector<XmlElement> find_all(const std::string& s, const std::string& name, std::size_t from, std::size_t to) {
  std::vector<XmlElement> out;
  std::size_t pos = from;
  while (auto e = find_element(s, name, pos, to)) {
    out.push_back(*e);
    pos = std::max(e->content_end, e->tag.end);
    if (pos >= to) break;
  }
  return out;
}

std::vector<std::uint8_t> base64_decode(const std::string& text, const std::string& where) {
  static const auto table = [] {
    std::array<int, 256> t{};
    t.fill(-1);
    const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(a[i])] = i;
    return t;
  }();
  std::vector<std::uint8_t> out;
  unsigned buf = 0;
  int bits = 0;
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c))) continue;
    if (c == '=') {  // padding ends a block; a new block may follow (VTK encodes header and data separately)
      bits = 0;
      buf = 0;
      continue;
    }
    const int v = table[static_cast<unsigned char>(c)];
    LD_CHECK_INPUT(v >= 0, "{}: invalid base64 character '{}'", where, c);
    buf = (buf << 6) | unsigned(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(std::uint8_t((buf >> bits) & 0xFF));
    }
  }
  return out;
}

struct VtkFileInfo {
  std::string path;
  std::size_t header_bytes = 4;  // UInt32 default, UInt64 with header_type="UInt64"
};

/// Values of a <DataArray> as doubles (ASCII or inline base64 binary, uncompressed, little-endian).
std::vector<double> read_data_array(const std::string& s, const XmlElement& e, const VtkFileInfo& info,
                                    const std::string& what) {
  const auto& at = e.tag.attrs;
  const std::string where = fmt::format("{}: {}", info.path, what);
  const std::string type = at.count("type") ? at.at("type") : "";
  const std::string format = at.count("format") ? at.at("format") : "ascii";
  std::vector<double> out;
  const std::string content = s.substr(e.content_begin, e.content_end - e.content_begin);
  if (format == "ascii") {
    std::istringstream in(content);
    std::string tok;
    while (in >> tok) {
      char* endp = nullptr;
      const double v = std::strtod(tok.c_str(), &endp);
      LD_CHECK_INPUT(endp && *endp == '\0', "{}: '{}' is not a number", where, tok);
      out.push_back(v);
    }
    return out;
  }
  LD_CHECK_INPUT(
      format == "binary",
      "{}: format=\"{}\" is not supported; save the file with ASCII or inline binary data (in ParaView: Data "
      "Mode Ascii or Binary, no compression)",
      where, format);
  std::size_t size = 0;
  bool is_float = false, is_signed = false;
  if (type == "Float32")
    size = 4, is_float = true;
  else if (type == "Float64")
    size = 8, is_float = true;
  else if (type == "Int8" || type == "UInt8")
    size = 1, is_signed = type[0] == 'I';
  else if (type == "Int16" || type == "UInt16")
    size = 2, is_signed = type[0] == 'I';
  else if (type == "Int32" || type == "UInt32")
    size = 4, is_signed = type[0] == 'I';
  else if (type == "Int64" || type == "UInt64")
    size = 8, is_signed = type[0] == 'I';
  else
    throw InputError(fmt::format("{}: type=\"{}\" is not supported", where, type));
  const auto bytes = base64_decode(content, where);
  LD_CHECK_INPUT(bytes.size() >= info.header_bytes, "{}: binary data shorter than its header", where);
  std::uint64_t nbytes = 0;
  for (std::size_t i = 0; i < info.header_bytes; ++i) nbytes |= std::uint64_t(bytes[i]) << (8 * i);
  LD_CHECK_INPUT(nbytes <= bytes.size() - info.header_bytes && nbytes % size == 0,
                 "{}: the binary header announces {} bytes, {} are present", where, nbytes,
                 bytes.size() - info.header_bytes);
  const std::uint8_t* p = bytes.data() + info.header_bytes;
  for (std::uint64_t i = 0; i < nbytes / size; ++i, p += size) {
    std::uint64_t u = 0;
    for (std::size_t b = 0; b < size; ++b) u |= std::uint64_t(p[b]) << (8 * b);
    double v;
    if (is_float) {
      if (size == 4) {
        std::uint32_t u32 = std::uint32_t(u);
        float f;
        std::memcpy(&f, &u32, 4);
        v = f;
      } else {
        std::memcpy(&v, &u, 8);
      }
    } else if (is_signed) {
      const int shift = int(64 - 8 * size);
      v = double(std::int64_t(u << shift) >> shift);
    } else {
      v = double(u);
    }
    out.push_back(v);
  }
  return out;
}

bool is_radius_name(std::string n) {
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return n == "radius" || n == "maximuminscribedsphereradius";
}

Graph parse_vtk(const std::string& path, double unit, bool unstructured) {
  const std::string s = read_text(path);
  const auto file = find_element(s, "VTKFile", 0, s.size());
  LD_CHECK_INPUT(file.has_value(), "{}: not a VTK XML file (no <VTKFile> element)", path);
  VtkFileInfo info{path, 4};
  const auto& fa = file->tag.attrs;
  const std::string want = unstructured ? "UnstructuredGrid" : "PolyData";
  LD_CHECK_INPUT(fa.count("type") && fa.at("type") == want, "{}: VTKFile type=\"{}\": expected \"{}\"", path,
                 fa.count("type") ? fa.at("type") : "", want);
  LD_CHECK_INPUT(!fa.count("compressor"), "{}: compressed data ({}) is not supported; save without compression", path,
                 fa.at("compressor"));
  LD_CHECK_INPUT(!fa.count("byte_order") || fa.at("byte_order") == "LittleEndian",
                 "{}: byte_order=\"{}\" is not supported", path, fa.count("byte_order") ? fa.at("byte_order") : "");
  if (fa.count("header_type")) {
    LD_CHECK_INPUT(fa.at("header_type") == "UInt32" || fa.at("header_type") == "UInt64",
                   "{}: header_type=\"{}\" is not supported", path, fa.at("header_type"));
    info.header_bytes = fa.at("header_type") == "UInt64" ? 8 : 4;
  }
  LD_CHECK_INPUT(!find_element(s, "AppendedData", 0, s.size()).has_value(),
                 "{}: appended data is not supported; save with ASCII or inline binary data", path);
  const auto piece = find_element(s, "Piece", file->content_begin, file->content_end);
  LD_CHECK_INPUT(piece.has_value(), "{}: no <Piece> element", path);
  const std::size_t pb = piece->content_begin, pe = piece->content_end;

  // Points.
  const auto points_el = find_element(s, "Points", pb, pe);
  LD_CHECK_INPUT(points_el.has_value(), "{}: no <Points> element", path);
  const auto points_da = find_element(s, "DataArray", points_el->content_begin, points_el->content_end);
  LD_CHECK_INPUT(points_da.has_value(), "{}: <Points> has no <DataArray>", path);
  const auto xyz = read_data_array(s, *points_da, info, "Points");
  LD_CHECK_INPUT(xyz.size() % 3 == 0, "{}: Points has {} values, not a multiple of 3", path, xyz.size());
  const std::size_t np = xyz.size() / 3;

  // Line cells: connectivity + offsets (+ types for .vtu).
  const auto cells_el = find_element(s, unstructured ? "Cells" : "Lines", pb, pe);
  LD_CHECK_INPUT(cells_el.has_value(), "{}: no <{}> element: the file has no lines", path,
                 unstructured ? "Cells" : "Lines");
  std::vector<double> conn, offs, types;
  bool have_conn = false, have_offs = false;
  for (const auto& da : find_all(s, "DataArray", cells_el->content_begin, cells_el->content_end)) {
    const std::string n = da.tag.attrs.count("Name") ? da.tag.attrs.at("Name") : "";
    if (n == "connectivity") conn = read_data_array(s, da, info, "connectivity"), have_conn = true;
    if (n == "offsets") offs = read_data_array(s, da, info, "offsets"), have_offs = true;
    if (n == "types") types = read_data_array(s, da, info, "types");
  }
  LD_CHECK_INPUT(have_conn && have_offs, "{}: <{}> needs DataArrays \"connectivity\" and \"offsets\"", path,
                 unstructured ? "Cells" : "Lines");
  const std::size_t ncells = offs.size();
  LD_CHECK_INPUT(!unstructured || types.size() == ncells, "{}: Cells has {} offsets but {} types", path, ncells,
                 types.size());

  // Radius: cell array first, else point array.
  std::vector<double> cell_radius, point_radius;
  for (const char* sec : {"CellData", "PointData"}) {
    const auto el = find_element(s, sec, pb, pe);
    if (!el) continue;
    for (const auto& da : find_all(s, "DataArray", el->content_begin, el->content_end)) {
      const std::string n = da.tag.attrs.count("Name") ? da.tag.attrs.at("Name") : "";
      if (!is_radius_name(n)) continue;
      auto v = read_data_array(s, da, info, std::string(sec) + " " + n);
      (std::string(sec) == "CellData" ? cell_radius : point_radius) = std::move(v);
      break;
    }
  }
  LD_CHECK_INPUT(!cell_radius.empty() || !point_radius.empty(),
                 "{}: no array named \"radius\" in <PointData> or <CellData>: the centreline radii are required", path);
  LD_CHECK_INPUT(cell_radius.empty() || cell_radius.size() == ncells, "{}: CellData radius has {} values for {} cells",
                 path, cell_radius.size(), ncells);
  LD_CHECK_INPUT(point_radius.empty() || point_radius.size() == np, "{}: PointData radius has {} values for {} points",
                 path, point_radius.size(), np);

  // Merge coincident points (writers often repeat a junction point in every line that meets there).
  Graph g;
  std::vector<std::int32_t> node_of_point(np);
  {
    std::map<std::array<long long, 3>, std::int32_t> seen;
    for (std::size_t i = 0; i < np; ++i) {
      const Vec3 p{xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
      LD_CHECK_INPUT(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z), "{}: point {} is not finite", path,
                     i);
      const std::array<long long, 3> key{std::llround(p.x * 1e6), std::llround(p.y * 1e6), std::llround(p.z * 1e6)};
      const auto it = seen.find(key);
      if (it != seen.end()) {
        node_of_point[i] = it->second;
      } else {
        node_of_point[i] = std::int32_t(g.nodes.size());
        seen.emplace(key, node_of_point[i]);
        g.nodes.push_back(p * unit);
        g.node_label.push_back(fmt::format("point {}", i));
      }
    }
  }
  std::size_t prev = 0;
  for (std::size_t c = 0; c < ncells; ++c) {
    const std::size_t end = std::size_t(offs[c]);
    LD_CHECK_INPUT(offs[c] >= double(prev) && end <= conn.size(), "{}: offsets[{}] = {:g} is out of order or range",
                   path, c, offs[c]);
    if (unstructured && types[c] != 3 && types[c] != 4) {  // VTK_LINE = 3, VTK_POLY_LINE = 4; other cells ignored
      prev = end;
      continue;
    }
    for (std::size_t k = prev; k + 1 < end; ++k) {
      const double ia = conn[k], ib = conn[k + 1];
      LD_CHECK_INPUT(ia >= 0 && ib >= 0 && ia < double(np) && ib < double(np),
                     "{}: line cell {} refers to point {:g}, {} points exist", path, c,
                     ia < 0 || ia >= double(np) ? ia : ib, np);
      const double r =
          !cell_radius.empty() ? cell_radius[c] : 0.5 * (point_radius[std::size_t(ia)] + point_radius[std::size_t(ib)]);
      g.edges.push_back({node_of_point[std::size_t(ia)], node_of_point[std::size_t(ib)], r * unit, "",
                         fmt::format("line cell {} (points {:g}-{:g})", c, ia, ib)});
    }
    prev = end;
  }
  return g;
}

}  // namespace

CentralAirways read_central_airways(const std::string& path, double length_unit) {
  auto ext = path.substr(path.find_last_of('.') == std::string::npos ? path.size() : path.find_last_of('.'));
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  Graph g;
  if (ext == ".json")
    g = parse_json(path, length_unit);
  else if (ext == ".vtp")
    g = parse_vtk(path, length_unit, false);
  else if (ext == ".vtu")
    g = parse_vtk(path, length_unit, true);
  else
    throw InputError(fmt::format(
        "{}: unknown central airway format '{}'; expected .json (docs/tree_import.md), .vtp or .vtu", path, ext));
  return graph_to_airways(g, path);
}

}  // namespace lungdose::tree
