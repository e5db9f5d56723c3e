#include "tree/build_tree.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/progress.hpp"
#include "core/timer.hpp"
#include "core/units.hpp"
#include "tree/clusters.hpp"
#include "tree/growth.hpp"
#include "tree/weibel.hpp"

namespace lungdose::tree {

using namespace lungdose::units;

AirwayTree build_tree(const geometry::Subject& subject, const TreeOptions& opts, std::uint64_t seed, TreeStats* stats,
                      const CentralAirways* imported, const CentrelineImportReport* import_report) {
  const Stopwatch total;
  opts.validate();
  Progress progress("building the airway tree", 5);  // shown only on a terminal, after 1 s
  TreeStats st;
  st.seed = seed;
  st.threads = omp_get_max_threads();

  Stopwatch sw;
  CentralAirways central;
  if (!imported) {
    LD_ASSERT(opts.central_airways.empty(),
              "tree.central_airways = '{}' is set but no imported airways were passed to build_tree (io reads it)",
              opts.central_airways);
    central = fit_central_airways(subject, opts, &st.fit);
    st.template_fitted = true;
  } else {
    central = *imported;
    assign_central_lobes(central, subject);
    st.imported = true;
    if (import_report) st.central_import = *import_report;
  }
  st.central_source = central.source;
  st.central_airways = central.airway_count();
  st.central_time_s = sw.seconds();
  progress.advance();

  sw = Stopwatch();
  const SeedPoints seeds = make_seeds(subject, opts.cluster_volume, seed);
  for (int l = 0; l < 5; ++l) st.seeds_per_lobe[l] = seeds.count(l);
  st.seeds = seeds.total();
  st.seeding_time_s = sw.seconds();
  progress.advance();

  sw = Stopwatch();
  GrowthResult grown = grow_airways(central, subject, seeds, opts);
  st.seeds_consumed = grown.seeds_consumed;
  st.length_terminals = grown.length_terminals;
  st.seed_terminals = grown.seed_terminals;
  st.containment_terminals = grown.containment_terminals;
  st.dropped_branches = grown.dropped_branches;
  st.containment_continued = grown.containment_continued;
  st.seeds_orphaned_dropped = grown.seeds_orphaned_dropped;
  st.seeds_orphaned_containment = grown.seeds_orphaned_containment;
  st.seeds_orphaned_length = grown.seeds_orphaned_length;
  st.growing_time_s = sw.seconds();
  progress.advance();

  sw = Stopwatch();
  AirwayTree tree = std::move(grown.tree);
  assign_diameters(tree, opts);
  {
    const auto ratios = subtree_diameter_ratios(tree, opts);
    double sum = 0, lo = 1e300, hi = -1e300;
    for (double r : ratios) sum += r, lo = std::min(lo, r), hi = std::max(hi, r);
    if (!ratios.empty())
      st.diameter_ratio_mean = sum / double(ratios.size()), st.diameter_ratio_min = lo, st.diameter_ratio_max = hi;
    st.diameter_law = opts.diameter_law == DiameterLaw::TerminalAnchored ? "terminal_anchored" : "fixed_ratio";
    st.diameter_order = opts.diameter_order == DiameterOrder::Horsfield ? "horsfield" : "strahler";
  }
  st.diameters_time_s = sw.seconds();
  progress.advance();

  sw = Stopwatch();
  st.shared_voxel_clusters = build_clusters(tree, subject);
  st.clusters_time_s = sw.seconds();
  progress.advance();

  check_invariants(tree);
  st.growth_time_s = total.seconds();
  if (stats) *stats = st;
  return tree;
}

namespace {

struct Moments {
  double n = 0, sum = 0, sum2 = 0, lo = 1e300, hi = -1e300;
  void add(double x) {
    n += 1, sum += x, sum2 += x * x;
    lo = std::min(lo, x), hi = std::max(hi, x);
  }
  double mean() const { return n > 0 ? sum / n : 0.0; }
  double sd() const { return n > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1))) : 0.0; }
  double min() const { return n > 0 ? lo : 0.0; }
  double max() const { return n > 0 ? hi : 0.0; }
};

/// Least-squares slope of y over x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = double(x.size());
  if (n < 2) return 0;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
  const double d = n * sxx - sx * sx;
  return d != 0 ? (n * sxy - sx * sy) / d : 0.0;
}

double round_to(double x, int digits) {
  const double f = std::pow(10.0, digits);
  return std::round(x * f) / f;
}

}  // namespace

OrderRatios order_ratios(const AirwayTree& t, bool strahler) {
  const auto& ord = strahler ? t.strahler_order : t.horsfield_order;
  OrderRatios r;
  for (auto o : ord) r.max_order = std::max<int>(r.max_order, o);
  std::vector<Moments> d(std::size_t(r.max_order) + 1), l(std::size_t(r.max_order) + 1);
  for (std::int32_t a = 0; a < t.airway_count(); ++a) d[ord[a]].add(2 * t.radius[a]), l[ord[a]].add(t.length[a]);
  std::vector<double> x, ln, ld, ll;
  for (int o = 1; o <= r.max_order; ++o) {
    if (d[o].n < 10) continue;
    x.push_back(o);
    ln.push_back(std::log10(d[o].n));
    ld.push_back(std::log10(d[o].mean()));
    ll.push_back(std::log10(l[o].mean()));
  }
  r.branching_ratio = std::pow(10.0, -slope(x, ln));
  r.diameter_ratio = std::pow(10.0, slope(x, ld));
  r.length_ratio = std::pow(10.0, slope(x, ll));
  return r;
}

nlohmann::json tree_stats_json(const AirwayTree& t, const TreeStats& st, const geometry::Subject& subject) {
  const std::int32_t n = t.airway_count();
  Moments term_gen, term_diam, angle_all, angle_grown, ld_grown, ld_all, cvol, len_grown;
  int max_gen = 0;
  std::int32_t grown = 0;
  for (std::int32_t a = 0; a < n; ++a) {
    max_gen = std::max<int>(max_gen, t.generation[a]);
    const double ld = t.length[a] / (2 * t.radius[a]);
    ld_all.add(ld);
    if (!t.is_central[a]) {
      ++grown;
      ld_grown.add(ld);
      len_grown.add(t.length[a] / kMillimetre);
    }
    if (t.parent[a] != kNone) {
      angle_all.add(t.branching_angle[a] / kDegree);
      if (!t.is_central[a]) angle_grown.add(t.branching_angle[a] / kDegree);
    }
    if (t.is_terminal(a)) {
      term_gen.add(t.generation[a]);
      term_diam.add(2 * t.radius[a] / kMillimetre);
    }
  }
  std::array<std::int32_t, 5> per_lobe{};
  double vsum = 0;
  for (std::int32_t c = 0; c < t.cluster_count(); ++c) {
    ++per_lobe[t.cluster_lobe[c] - 1];
    vsum += t.cluster_volume[c];
    cvol.add(t.cluster_volume[c] / kCubicMillimetre);
  }
  const double gas = subject.total_gas_volume();
  nlohmann::json j;
  j["airways"] = n;
  j["central_airways"] = st.central_airways;
  j["grown_airways"] = grown;
  j["clusters"] = t.cluster_count();
  j["max_generation"] = max_gen;
  j["terminal_generation"] = {{"mean", round_to(term_gen.mean(), 3)},
                              {"sd", round_to(term_gen.sd(), 3)},
                              {"min", int(term_gen.min())},
                              {"max", int(term_gen.max())}};
  j["branching_angle_deg"] = {{"mean", round_to(angle_all.mean(), 3)},
                              {"sd", round_to(angle_all.sd(), 3)},
                              {"mean_grown", round_to(angle_grown.mean(), 3)}};
  j["terminal_diameter_mm"] = {{"mean", round_to(term_diam.mean(), 4)},
                               {"sd", round_to(term_diam.sd(), 4)},
                               {"min", round_to(term_diam.min(), 4)},
                               {"max", round_to(term_diam.max(), 4)}};
  j["length_to_diameter"] = {{"mean", round_to(ld_grown.mean(), 3)},
                             {"sd", round_to(ld_grown.sd(), 3)},
                             {"mean_all_airways", round_to(ld_all.mean(), 3)},
                             {"of", "grown airways"}};
  j["grown_length_mm"] = {{"mean", round_to(len_grown.mean(), 4)},
                          {"min", round_to(len_grown.min(), 5)},
                          {"max", round_to(len_grown.max(), 4)}};
  nlohmann::json cpl, cfrac, gfrac, spl;
  for (int l = 0; l < 5; ++l) {
    const std::string name(geometry::kLobeNames[l]);
    cpl[name] = per_lobe[l];
    cfrac[name] = t.cluster_count() > 0 ? round_to(double(per_lobe[l]) / t.cluster_count(), 5) : 0.0;
    gfrac[name] = gas > 0 ? round_to(subject.lobe_gas_volume[l] / gas, 5) : 0.0;
    spl[name] = st.seeds_per_lobe[l];
  }
  j["clusters_per_lobe"] = cpl;
  j["cluster_fraction_per_lobe"] = cfrac;
  j["gas_volume_fraction_per_lobe"] = gfrac;
  j["seeds_per_lobe"] = spl;
  j["seeds"] = st.seeds;
  j["seeds_consumed"] = st.seeds_consumed;
  j["seeds_unused"] = {{"after_length_limit", st.seeds_orphaned_length},
                       {"after_containment", st.seeds_orphaned_containment},
                       {"after_dropped_branch", st.seeds_orphaned_dropped}};
  j["terminations"] = {
      {"length_limit", st.length_terminals},     {"single_seed", st.seed_terminals},
      {"containment", st.containment_terminals}, {"containment_continued", st.containment_continued},
      {"dropped_branches", st.dropped_branches}, {"clusters_sharing_a_voxel", st.shared_voxel_clusters}};
  j["cluster_volume_mm3"] = {
      {"mean", round_to(cvol.mean(), 3)}, {"min", round_to(cvol.min(), 3)}, {"max", round_to(cvol.max(), 3)}};
  j["cluster_volume_sum_mL"] = vsum / kMillilitre;
  j["lung_gas_volume_mL"] = gas / kMillilitre;
  const OrderRatios h = order_ratios(t, false), s = order_ratios(t, true);
  j["horsfield"] = {{"max_order", h.max_order},
                    {"branching_ratio", round_to(h.branching_ratio, 4)},
                    {"diameter_ratio", round_to(h.diameter_ratio, 4)},
                    {"length_ratio", round_to(h.length_ratio, 4)}};
  j["strahler"] = {{"max_order", s.max_order},
                   {"branching_ratio", round_to(s.branching_ratio, 4)},
                   {"diameter_ratio", round_to(s.diameter_ratio, 4)},
                   {"length_ratio", round_to(s.length_ratio, 4)}};
  j["diameters"] = {{"law", st.diameter_law},
                    {"order", st.diameter_order},
                    {"ratio_mean", round_to(st.diameter_ratio_mean, 4)},
                    {"ratio_min", round_to(st.diameter_ratio_min, 4)},
                    {"ratio_max", round_to(st.diameter_ratio_max, 4)}};
  j["central"] = {{"source", st.central_source}};
  if (st.imported) {
    const auto& r = st.central_import;
    j["central"]["import"] = {{"points", r.points},
                              {"segments", r.segments},
                              {"airways", r.airways},
                              {"radii_adjusted", r.radii_adjusted},
                              {"largest_child_radius_ratio", round_to(r.largest_child_ratio, 4)}};
  }
  if (st.template_fitted) {
    const Vec3 c = st.fit.carina / kMillimetre;
    j["central"]["carina_mm"] = {round_to(c.x, 2), round_to(c.y, 2), round_to(c.z, 2)};
    j["central"]["right_main_length_mm"] = round_to(st.fit.right_main_length / kMillimetre, 2);
    j["central"]["right_main_angle_deg"] = round_to(st.fit.right_main_angle / kDegree, 2);
    j["central"]["left_main_length_mm"] = round_to(st.fit.left_main_length / kMillimetre, 2);
    j["central"]["left_main_angle_deg"] = round_to(st.fit.left_main_angle / kDegree, 2);
    j["central"]["midline_x_mm"] = round_to(st.fit.midline_x / kMillimetre, 2);
    j["central"]["medial_surface_x_mm"] = {{"right", round_to(st.fit.right_medial_x / kMillimetre, 2)},
                                           {"left", round_to(st.fit.left_medial_x / kMillimetre, 2)}};
    j["central"]["main_bronchi_in_adult_range"] = st.fit.main_bronchi_adult;
    j["central"]["main_bronchi_note"] = st.fit.note;
  }
  j["growth_time_s"] = round_to(st.growth_time_s, 4);
  j["time_s"] = {{"central", round_to(st.central_time_s, 4)},   {"seeds", round_to(st.seeding_time_s, 4)},
                 {"growth", round_to(st.growing_time_s, 4)},    {"diameters", round_to(st.diameters_time_s, 4)},
                 {"clusters", round_to(st.clusters_time_s, 4)}, {"total", round_to(st.growth_time_s, 4)}};
  j["threads"] = st.threads;
  j["seed"] = st.seed;
  j["hash"] = fmt::format("{:016x}", tree_hash(t));
  return j;
}

std::string tree_generations_csv(const AirwayTree& t) {
  int max_gen = 0;
  for (auto g : t.generation) max_gen = std::max<int>(max_gen, g);
  std::vector<Moments> d(max_gen + 1), l(max_gen + 1), ang(max_gen + 1), ld(max_gen + 1);
  std::vector<std::int32_t> terms(max_gen + 1, 0);
  for (std::int32_t a = 0; a < t.airway_count(); ++a) {
    const int g = t.generation[a];
    d[g].add(2 * t.radius[a] / kMillimetre);
    l[g].add(t.length[a] / kMillimetre);
    if (t.parent[a] != kNone) ang[g].add(t.branching_angle[a] / kDegree);
    ld[g].add(t.length[a] / (2 * t.radius[a]));
    if (t.is_terminal(a)) ++terms[g];
  }
  const OrderRatios h = order_ratios(t, false), s = order_ratios(t, true);
  std::string out;
  out += "# lungdose airway tree per generation (0 = trachea); weibel_*: Weibel (1963) symmetric model A\n";
  out += fmt::format(
      "# Horsfield ratios (orders with >= 10 airways): branching {:.4f}, diameter {:.4f}, length {:.4f}; max order "
      "{}\n",
      h.branching_ratio, h.diameter_ratio, h.length_ratio, h.max_order);
  out += fmt::format(
      "# Strahler ratios (orders with >= 10 airways): branching {:.4f}, diameter {:.4f}, length {:.4f}; max order {}\n",
      s.branching_ratio, s.diameter_ratio, s.length_ratio, s.max_order);
  out +=
      "generation,airways,terminals,diameter_mm_mean,diameter_mm_sd,length_mm_mean,length_mm_sd,"
      "branching_angle_deg_mean,branching_angle_deg_sd,length_to_diameter_mean,length_to_diameter_sd,"
      "weibel_airways,weibel_diameter_mm,weibel_length_mm,weibel_length_to_diameter\n";
  for (int g = 0; g <= max_gen; ++g) {
    out += fmt::format("{},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.3f},{:.3f},{:.3f},{:.3f}", g, int(d[g].n), terms[g],
                       d[g].mean(), d[g].sd(), l[g].mean(), l[g].sd(), ang[g].mean(), ang[g].sd(), ld[g].mean(),
                       ld[g].sd());
    if (g < int(kWeibelA.size())) {
      const auto& w = kWeibelA[g];
      out += fmt::format(",{:.0f},{:.4g},{:.4g},{:.3f}\n", std::ldexp(1.0, g), w.diameter / kMillimetre,
                         w.length / kMillimetre, w.length / w.diameter);
    } else {
      out += ",,,,\n";
    }
  }
  return out;
}

std::string tree_orders_csv(const AirwayTree& t) {
  std::string out = "ordering,order,airways,diameter_mm_mean,length_mm_mean\n";
  for (int pass = 0; pass < 2; ++pass) {
    const auto& ord = pass == 0 ? t.horsfield_order : t.strahler_order;
    int mx = 0;
    for (auto o : ord) mx = std::max<int>(mx, o);
    std::vector<Moments> d(mx + 1), l(mx + 1);
    for (std::int32_t a = 0; a < t.airway_count(); ++a)
      d[ord[a]].add(2 * t.radius[a] / kMillimetre), l[ord[a]].add(t.length[a] / kMillimetre);
    for (int o = 1; o <= mx; ++o)
      out += fmt::format("{},{},{},{:.4f},{:.4f}\n", pass == 0 ? "horsfield" : "strahler", o, int(d[o].n), d[o].mean(),
                         l[o].mean());
  }
  return out;
}

std::uint64_t tree_hash(const AirwayTree& t) {
  Fnv1a f;
  f.vec(t.node_position);
  f.vec(t.proximal_node), f.vec(t.distal_node), f.vec(t.parent), f.vec(t.first_child), f.vec(t.child_count);
  f.vec(t.radius), f.vec(t.length), f.vec(t.generation), f.vec(t.horsfield_order), f.vec(t.strahler_order);
  f.vec(t.lobe), f.vec(t.branching_angle), f.vec(t.is_central), f.vec(t.cluster_of);
  f.vec(t.cluster_airway), f.vec(t.cluster_position), f.vec(t.cluster_volume), f.vec(t.cluster_lobe),
      f.vec(t.cluster_region);
  f.vec(t.cluster_voxel_offset), f.vec(t.cluster_voxels), f.vec(t.cluster_voxel_fraction);
  return f.h;
}

}  // namespace lungdose::tree
