#include "io/centreline_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "core/error.hpp"
#include "core/units.hpp"
#include "io/vtk_xml_reader.hpp"

namespace lungdose::io {

using namespace lungdose::units;

namespace {

/// Centrelines as a file gives them, in metres: points with optional radii, edges with optional radii.
struct RawLines {
  std::vector<Vec3> point;
  std::vector<double> point_radius;  ///< NaN: none (the mean of its edges' radii)
  struct Edge {
    std::int32_t a, b;
    double radius;  ///< NaN: none (the edge's points carry it)
    std::string name;
  };
  std::vector<Edge> edge;
  std::int32_t root = -1;
};

/// An edge radius becomes a point at the edge's middle (see the header).
tree::CentrelineGraph to_graph(const RawLines& raw, const std::string& path, std::vector<std::string>* names) {
  tree::CentrelineGraph g;
  g.source = path;
  g.root = raw.root;
  g.point = raw.point;
  g.radius = raw.point_radius;
  std::vector<double> sum(raw.point.size(), 0.0);
  std::vector<int> n(raw.point.size(), 0);
  for (const auto& e : raw.edge)
    if (!std::isnan(e.radius)) sum[e.a] += e.radius, sum[e.b] += e.radius, ++n[e.a], ++n[e.b];
  for (std::size_t v = 0; v < g.radius.size(); ++v)
    if (std::isnan(g.radius[v])) {
      LD_ASSERT(n[v] > 0, "{}: point {} has no radius and no edge with one", path, v);
      g.radius[v] = sum[v] / n[v];
    }
  if (names) names->clear();
  for (const auto& e : raw.edge) {
    if (std::isnan(e.radius)) {
      g.segment.push_back({e.a, e.b});
      if (names) names->push_back(e.name);
      continue;
    }
    const auto m = std::int32_t(g.point.size());
    g.point.push_back(0.5 * (raw.point[e.a] + raw.point[e.b]));
    g.radius.push_back(e.radius);
    g.segment.push_back({e.a, m});
    g.segment.push_back({m, e.b});
    if (names) names->push_back(e.name), names->push_back(e.name);
  }
  return g;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  LD_CHECK_INPUT(in.good(), "{}: cannot open the central airway file", path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string mm(const Vec3& p) {
  return fmt::format("({:.1f}, {:.1f}, {:.1f}) mm", p.x / kMillimetre, p.y / kMillimetre, p.z / kMillimetre);
}

// ---------- JSON ----------

RawLines parse_json(const std::string& path, double default_unit) {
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
  RawLines g;
  std::unordered_map<std::int64_t, std::int32_t> index_of;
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
      r = n["radius"].get<double>();
      LD_CHECK_INPUT(std::isfinite(r) && r > 0, "{}: nodes[{}].radius = {:g}: a radius must be > 0", path, i, r);
      r *= unit;
    }
    index_of[id] = std::int32_t(g.point.size());
    g.point.push_back(p * unit);
    g.point_radius.push_back(r);
  }
  const auto& edges = j["edges"];
  std::vector<int> degree(g.point.size(), 0);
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
    LD_CHECK_INPUT(ends[0] != ends[1], "{}: edges[{}] joins node {} to itself", path, i, e["from"].get<std::int64_t>());
    LD_CHECK_INPUT(norm(g.point[ends[0]] - g.point[ends[1]]) > 0,
                   "{}: edges[{}] has zero length (its nodes coincide at {})", path, i, mm(g.point[ends[0]]));
    double r = std::nan("");
    if (e.contains("radius")) {
      LD_CHECK_INPUT(e["radius"].is_number(), "{}: edges[{}].radius: expected a number", path, i);
      r = e["radius"].get<double>();
      LD_CHECK_INPUT(std::isfinite(r) && r > 0, "{}: edges[{}].radius = {:g} mm: a radius must be > 0", path, i,
                     r * unit / kMillimetre);
      r *= unit;
    } else {
      LD_CHECK_INPUT(!std::isnan(g.point_radius[ends[0]]) && !std::isnan(g.point_radius[ends[1]]),
                     "{}: edges[{}].radius: missing (give it on the edge, or on both of its nodes)", path, i);
    }
    std::string name;
    if (e.contains("name")) {
      LD_CHECK_INPUT(e["name"].is_string(), "{}: edges[{}].name: expected a string", path, i);
      name = e["name"].get<std::string>();
    }
    ++degree[ends[0]], ++degree[ends[1]];
    g.edge.push_back({ends[0], ends[1], r, std::move(name)});
  }
  for (std::size_t i = 0; i < degree.size(); ++i)
    LD_CHECK_INPUT(degree[i] > 0, "{}: nodes[{}] (id {}) belongs to no edge (a disconnected centreline graph)", path, i,
                   nodes[i]["id"].get<std::int64_t>());
  if (j.contains("root")) {
    LD_CHECK_INPUT(j["root"].is_number_integer() && index_of.count(j["root"].get<std::int64_t>()),
                   "{}: root = {}: expected the id of a node", path, j["root"].dump());
    g.root = index_of[j["root"].get<std::int64_t>()];
  }
  return g;
}

// ---------- VTK XML ----------

bool is_radius_name(std::string n) {
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return n == "radius" || n == "maximuminscribedsphereradius";
}

const VtkArray* radius_array(const std::vector<VtkArray>& arrays) {
  for (const auto& a : arrays)
    if (is_radius_name(a.name)) return &a;
  return nullptr;
}

RawLines parse_vtk(const std::string& path, double unit) {
  const VtkDataSet ds = read_vtk_xml(path);
  LD_CHECK_INPUT(
      ds.type == "PolyData" || ds.type == "UnstructuredGrid",
      "{}: VTKFile type=\"{}\" holds no lines; centrelines come as PolyData (.vtp) or UnstructuredGrid (.vtu)", path,
      ds.type);
  const bool ug = ds.type == "UnstructuredGrid";
  // Line cells and their index among all cells (cell data are per cell; PolyData orders verts first).
  const VtkCells& cells = ug ? ds.cells : ds.lines;
  const std::size_t first_cell = ug ? 0 : ds.verts.count();
  std::vector<std::size_t> line_cells;
  for (std::size_t c = 0; c < cells.count(); ++c)
    if (!ug || cells.types[c] == 3 || cells.types[c] == 4) line_cells.push_back(c);  // VTK_LINE, VTK_POLY_LINE
  LD_CHECK_INPUT(!line_cells.empty(), "{}: no line cells ({}): nothing to import", path,
                 ug ? "<Cells> of type 3 or 4" : "<Lines>");

  const VtkArray* cell_r = radius_array(ds.cell_data);
  const VtkArray* point_r = cell_r ? nullptr : radius_array(ds.point_data);
  LD_CHECK_INPUT(cell_r || point_r,
                 "{}: no array named \"radius\" in <PointData> or <CellData>: the centreline radii are required", path);
  const VtkArray& ra = cell_r ? *cell_r : *point_r;
  const std::string rwhere = fmt::format("<{}> DataArray \"{}\"", cell_r ? "CellData" : "PointData", ra.name);
  LD_CHECK_INPUT(ra.components == 1, "{}: {}: NumberOfComponents = {}, expected 1", path, rwhere, ra.components);
  const std::vector<double> rv = ra.to_doubles();
  auto check_radius = [&](std::size_t i) {
    LD_CHECK_INPUT(std::isfinite(rv[i]) && rv[i] > 0, "{}: {}: value {} = {:g}: a radius must be > 0", path, rwhere, i,
                   rv[i]);
    return rv[i] * unit;
  };

  // Points on lines, merged by position; each keeps the mean of its radii (point data) or of its cells' radii.
  RawLines g;
  std::vector<std::int32_t> node_of(ds.points.size(), -1);
  std::map<std::array<long long, 3>, std::int32_t> seen;
  std::vector<double> rsum;
  std::vector<int> rcount;
  auto node = [&](std::size_t i) {
    if (node_of[i] >= 0) return node_of[i];
    const Vec3& p = ds.points[i];
    LD_CHECK_INPUT(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z),
                   "{}: <Points>: point {} is not finite", path, i);
    const std::array<long long, 3> key{std::llround(p.x * 1e6), std::llround(p.y * 1e6), std::llround(p.z * 1e6)};
    const auto [it, fresh] = seen.emplace(key, std::int32_t(g.point.size()));
    if (fresh) {
      g.point.push_back(p * unit);
      rsum.push_back(0);
      rcount.push_back(0);
    }
    node_of[i] = it->second;
    if (point_r) rsum[it->second] += check_radius(i), ++rcount[it->second];
    return node_of[i];
  };
  for (std::size_t c : line_cells) {
    const std::size_t b = cells.begin(c), e = cells.end(c);
    const double r = cell_r ? check_radius(first_cell + c) : 0;
    for (std::size_t k = b; k < e; ++k) {
      const std::int32_t v = node(std::size_t(cells.connectivity[k]));
      if (cell_r) rsum[v] += r, ++rcount[v];
    }
    for (std::size_t k = b; k + 1 < e; ++k) {
      const std::int32_t u = node_of[cells.connectivity[k]], v = node_of[cells.connectivity[k + 1]];
      LD_CHECK_INPUT(u != v, "{}: line cell {} (points {}-{}) has zero length: both ends at {}", path, c,
                     cells.connectivity[k], cells.connectivity[k + 1], mm(g.point[u]));
      // A two-point cell carries its cell radius on a midpoint; polyline interior points carry it themselves.
      g.edge.push_back({u, v, cell_r && e - b == 2 ? r : std::nan(""), std::string()});
    }
  }
  g.point_radius.resize(g.point.size());
  for (std::size_t v = 0; v < g.point.size(); ++v) g.point_radius[v] = rsum[v] / rcount[v];
  return g;
}

std::string lower_extension(const std::string& path) {
  const std::string e = std::filesystem::path(path).extension().string();
  std::string out(e);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return out;
}

}  // namespace

tree::CentrelineGraph read_centreline_graph(const std::string& path, double length_unit,
                                            std::vector<std::string>* segment_name) {
  const std::string ext = lower_extension(path);
  RawLines raw;
  if (ext == ".json")
    raw = parse_json(path, length_unit);
  else if (ext == ".vtp" || ext == ".vtu")
    raw = parse_vtk(path, length_unit);
  else
    throw InputError(fmt::format(
        "{}: unknown central airway format '{}'; expected .json (docs/tree_import.md), .vtp or .vtu", path, ext));
  return to_graph(raw, path, segment_name);
}

tree::CentralAirways read_central_airways(const std::string& path, double length_unit,
                                          tree::CentrelineImportReport* report) {
  std::vector<std::string> names;
  const tree::CentrelineGraph g = read_centreline_graph(path, length_unit, &names);
  tree::CentrelineImportReport rep;
  tree::CentralAirways ca = tree::central_airways_from_graph(g, 1.5, &rep);
  for (std::size_t s = names.size(); s-- > 0;)  // backwards: the first named edge in file order wins
    if (!names[s].empty()) ca.name[rep.segment_airway[s]] = names[s];
  if (report) *report = std::move(rep);
  return ca;
}

tree::CentralAirways read_central_airways(const tree::TreeOptions& opts, tree::CentrelineImportReport* report) {
  LD_ASSERT(!opts.central_airways.empty(), "read_central_airways: tree.central_airways is empty");
  std::filesystem::path p(opts.central_airways);
  if (p.is_relative() && !opts.case_dir.empty()) p = std::filesystem::path(opts.case_dir) / p;
  return read_central_airways(p.string(), opts.central_airways_unit, report);
}

nlohmann::json central_airways_to_json(const tree::CentralAirways& ca) {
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

}  // namespace lungdose::io
