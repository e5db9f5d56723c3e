#include "io/study.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "analysis/metrics.hpp"
#include "config/load.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/mpi.hpp"
#include "core/timer.hpp"
#include "geometry/lobe.hpp"
#include "io/pipeline.hpp"
#include "io/reference_csv.hpp"
#include "io/report.hpp"

namespace lungdose::io {

namespace fs = std::filesystem;

namespace {

std::string where(const std::string& file, const toml::node& n) { return fmt::format("{}:{}", file, n.source().begin.line); }

std::vector<std::string> string_list(const toml::node* n, const std::string& file, const std::string& key,
                                     std::vector<std::string>& problems) {
  std::vector<std::string> out;
  if (!n) return out;
  const auto* arr = n->as_array();
  if (!arr) {
    problems.push_back(fmt::format("{}: {}: expected an array of \"KEY=VALUE\" strings", where(file, *n), key));
    return out;
  }
  for (const auto& e : *arr) {
    if (!e.is_string()) {
      problems.push_back(fmt::format("{}: {}: expected \"KEY=VALUE\" strings", where(file, e), key));
      continue;
    }
    out.push_back(*e.value<std::string>());
  }
  return out;
}

std::string resolve(const std::string& path, const fs::path& dir) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return (dir / path).string();
}

double num(const nlohmann::json& j, std::initializer_list<const char*> path) {
  const nlohmann::json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return std::nan("");
    p = &(*p)[k];
  }
  return p->is_number() ? p->get<double>() : std::nan("");
}

std::string csv_num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : ""; }

/// The headline figures of one case, from its summary.json.
struct CaseRow {
  StudyCase c;
  nlohmann::json summary;
};

/// The lobe names (geometry::kLobeNames) as strings for JSON paths.
const std::array<std::string, geometry::kLobeCount> kLobes = [] {
  std::array<std::string, geometry::kLobeCount> a;
  for (int l = 0; l < geometry::kLobeCount; ++l) a[std::size_t(l)] = std::string(geometry::kLobeNames[std::size_t(l)]);
  return a;
}();

void put(std::string& s, double v) {
  s.push_back(',');
  s += csv_num(v);
}

std::string summary_csv(const std::vector<CaseRow>& rows) {
  std::string s = "case,subject,aerosol,breathing";
  s += ",mmad_um,gsd,tidal_volume_mL,particles,mouth_throat,airways,alveolar,exhaled,airborne,deposited,cadf";
  for (const std::string& l : kLobes) s += fmt::format(",{}_deposition,{}_volume", l, l);
  s += ",right,left,midline,central_right,peripheral_right,c_to_p_right,nc_to_p_right,central_left,peripheral_left,"
       "c_to_p_left,nc_to_p_left,region_normalised,rest_normalised,total_time_s\n";
  for (const auto& r : rows) {
    const auto& j = r.summary;
    s += fmt::format("{},{},{},{}", r.c.id, r.c.subject, r.c.aerosol, r.c.breathing);
    const auto& aw = j["case"]["as_written"];
    put(s, num(aw, {"aerosol", "mmad_um"}));
    put(s, num(aw, {"aerosol", "gsd"}));
    put(s, num(aw, {"breathing", "tidal_volume_mL"}));
    put(s, num(j, {"particles", "count"}));
    for (const char* k : {"mouth_throat", "airways", "alveolar", "exhaled", "airborne", "deposited"})
      put(s, num(j, {"mass_balance", k}));
    put(s, num(j, {"deposition", "cadf"}));
    const double total_v = [&] {
      double t = 0;
      for (const std::string& l : kLobes) t += num(j, {"subject", "lobes", l.c_str(), "gas_volume_mL"});
      return t;
    }();
    for (const std::string& l : kLobes)
    {
      put(s, num(j, {"deposition", "lobes", l.c_str()}));
      put(s, num(j, {"subject", "lobes", l.c_str(), "gas_volume_mL"}) / total_v);
    }
    put(s, num(j, {"deposition", "lungs", "right"}));
    put(s, num(j, {"deposition", "lungs", "left"}));
    put(s, num(j, {"deposition", "lungs_midline"}));
    for (const char* side : {"right", "left"})
      for (const char* k : {"central", "peripheral", "c_to_p", "nc_to_p"})
        put(s, num(j, {"deposition", "central_peripheral", side, k}));
    put(s, num(j, {"deposition", "region", "region", "normalised"}));
    put(s, num(j, {"deposition", "region", "rest", "normalised"}));
    put(s, num(j, {"timings_s", "total"}));
    s.push_back('\n');
  }
  return s;
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

/// A self-contained study page: case table with links, and distribution plots (plotly, inlined).
std::string study_html(const std::string& title, const nlohmann::json& data, const std::string& plot_js) {
  const std::string plotly = escape_for_script(default_report_assets().plotly_js);
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + html_escape(title) +
                  "</title>\n<style>body{font-family:system-ui,sans-serif;margin:2em;max-width:1200px}"
                  "table{border-collapse:collapse;font-size:0.85em}td,th{border:1px solid #ccc;padding:3px 6px;text-align:right}"
                  ".plot{width:100%;height:420px}</style>\n<script>" + plotly + "</script></head><body>\n<h1>" +
                  html_escape(title) + "</h1>\n<div id=\"content\"></div>\n<script>\nconst DATA = " +
                  escape_for_script(data.dump()) + ";\n" + plot_js + "\n</script></body></html>\n";
  return h;
}

const char* kStudyJs = R"JS(
const c = document.getElementById('content');
function el(tag, html) { const e = document.createElement(tag); if (html) e.innerHTML = html; c.appendChild(e); return e; }
function plot(title, traces, layout) {
  el('h2', title);
  const d = el('div'); d.className = 'plot';
  Plotly.newPlot(d, traces, Object.assign({margin: {t: 20}}, layout || {}), {responsive: true});
}
const cases = DATA.cases;
let t = '<tr><th>case</th><th>subject</th><th>aerosol</th><th>breathing</th><th>mouth-throat</th><th>airways</th>' +
        '<th>alveolar</th><th>exhaled</th><th>CADF</th><th>report</th></tr>';
for (const r of cases) {
  const f = (x) => (x === null || x === undefined) ? '' : (100 * x).toFixed(1) + ' %';
  t += `<tr><td>${r.id}</td><td>${r.subject}</td><td>${r.aerosol}</td><td>${r.breathing}</td><td>${f(r.mouth_throat)}</td>` +
       `<td>${f(r.airways)}</td><td>${f(r.alveolar)}</td><td>${f(r.exhaled)}</td><td>${f(r.cadf)}</td>` +
       `<td><a href="${r.id}/report.html">report</a></td></tr>`;
}
el('h2', 'Cases'); el('table', t);
if (DATA.failed && DATA.failed.length) el('p', '<b>Failed cases:</b> ' + DATA.failed.map(f => f.id + ': ' + f.error).join('<br>'));
const lobes = ['RUL', 'RML', 'RLL', 'LUL', 'LLL'];
const dep = [], vol = [];
for (const l of lobes) {
  dep.push({type: 'box', name: l, y: cases.map(r => r.lobes[l]), boxpoints: 'all', jitter: 0.4, marker: {color: '#1f77b4'}, legendgroup: 'd', showlegend: l === 'RUL', text: cases.map(r => r.id)});
  vol.push({type: 'box', name: l, y: cases.map(r => r.volume[l]), boxpoints: 'all', jitter: 0.4, marker: {color: '#aaaaaa'}, legendgroup: 'v', showlegend: l === 'RUL'});
}
dep[0].legendgroup = 'd'; dep.forEach(d => d.name = d.name); dep[0].showlegend = true;
plot('Lobar deposition (fraction of lung dose, blue) next to lobar gas volume fraction (grey), all cases',
     dep.map((d, i) => Object.assign(d, {x: cases.map(() => lobes[i] + ' deposition')})).concat(
     vol.map((v, i) => Object.assign(v, {x: cases.map(() => lobes[i] + ' volume')}))), {showlegend: false, yaxis: {title: 'fraction'}});
plot('Central / peripheral ratio per lung (C/P and volume-normalised nC/P)', [
  {type: 'box', name: 'C/P right', y: cases.map(r => r.cp.right.c_to_p), boxpoints: 'all'},
  {type: 'box', name: 'nC/P right', y: cases.map(r => r.cp.right.nc_to_p), boxpoints: 'all'},
  {type: 'box', name: 'C/P left', y: cases.map(r => r.cp.left.c_to_p), boxpoints: 'all'},
  {type: 'box', name: 'nC/P left', y: cases.map(r => r.cp.left.nc_to_p), boxpoints: 'all'}], {showlegend: false});
plot('Mass balance (fractions of the inhaled mass), all cases', ['mouth_throat', 'airways', 'alveolar', 'exhaled', 'airborne'].map(k =>
  ({type: 'box', name: k, y: cases.map(r => r[k]), boxpoints: 'all'})), {showlegend: false});
if (DATA.region_cases && DATA.region_cases.length) {
  plot('Volume-normalised deposition: region vs rest of the lung', [
    {type: 'bar', name: 'region (e.g. fibrotic)', x: DATA.region_cases.map(r => r.id), y: DATA.region_cases.map(r => r.region)},
    {type: 'bar', name: 'rest', x: DATA.region_cases.map(r => r.id), y: DATA.region_cases.map(r => r.rest)}], {barmode: 'group'});
}
if (DATA.metrics) {
  const m = DATA.metrics, pts = m.points;
  plot(`Predicted vs measured fractions (Pearson r = ${m.pearson === null ? 'n/a' : m.pearson.toFixed(3)})`, [
    {type: 'scatter', mode: 'markers', x: pts.map(p => p.measured), y: pts.map(p => p.predicted), text: pts.map(p => p.case + ' ' + p.region), name: 'points'},
    {type: 'scatter', mode: 'lines', x: [0, 1], y: [0, 1], name: 'identity'}], {xaxis: {title: 'measured'}, yaxis: {title: 'predicted'}});
  plot('Misattributed mass error (predicted - measured)', [{type: 'box', y: pts.map(p => p.predicted - p.measured), boxpoints: 'all', name: 'error'}]);
}
)JS";

}  // namespace

Study read_study(const std::string& path) {
  std::ifstream in(path);
  LD_CHECK_INPUT(in.good(), "{}: cannot open study file (does it exist?)", path);
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}: cannot parse TOML: {}", path, e.source().begin.line, e.description()));
  }
  const fs::path dir = fs::absolute(path).parent_path();
  std::vector<std::string> problems;
  Study s;
  s.file = path;
  s.name = t["study"]["name"].value_or(fs::path(path).stem().string());
  s.base_case = resolve(t["study"]["case"].value_or(std::string()), dir);
  s.measured = resolve(t["study"]["measured"].value_or(std::string()), dir);
  const auto study_set = string_list(t["study"]["set"].node(), path, "study.set", problems);
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    if (key != "study" && key != "subjects" && key != "aerosols" && key != "breathing" && key != "cases")
      problems.push_back(fmt::format("{}: {}: unknown section (valid: study, subjects, aerosols, breathing, cases)", where(path, v), key));
  }
  if (const auto* st = t["study"].as_table())
    for (auto&& [k, v] : *st) {
      const std::string key(k.str());
      if (key != "name" && key != "case" && key != "set" && key != "measured")
        problems.push_back(fmt::format("{}: study.{}: unknown key (valid: name, case, set, measured)", where(path, v), key));
    }
  if (!s.base_case.empty() && !fs::exists(s.base_case))
    problems.push_back(fmt::format("{}: study.case = \"{}\": file not found", path, s.base_case));
  if (!s.measured.empty() && !fs::exists(s.measured))
    problems.push_back(fmt::format("{}: study.measured = \"{}\": file not found", path, s.measured));

  // Named groups of overrides.
  std::map<std::string, std::map<std::string, std::vector<std::string>>> groups;
  for (const char* g : {"subjects", "aerosols", "breathing"}) {
    auto& m = groups[g];
    if (const auto* gt = t[g].as_table())
      for (auto&& [name, v] : *gt) {
        const auto* vt = v.as_table();
        if (!vt) {
          problems.push_back(fmt::format("{}: {}.{}: expected a table with `set = [...]`", where(path, v), g, name.str()));
          continue;
        }
        m[std::string(name.str())] = string_list(vt->get("set"), path, fmt::format("{}.{}.set", g, name.str()), problems);
      }
    if (m.empty()) m[""] = {};  // a missing dimension contributes nothing
  }
  auto add_case = [&](StudyCase c, const std::vector<std::string>& own, const std::string& loc) {
    std::vector<std::string> ov = study_set;
    struct Dim {
      const char* group;     // section of the study file
      const char* singular;  // for messages
      std::string* name;
    };
    const Dim dims[] = {{"subjects", "subject", &c.subject}, {"aerosols", "aerosol", &c.aerosol}, {"breathing", "breathing pattern", &c.breathing}};
    for (const auto& [g, singular, name] : dims) {
      const auto it = groups[g].find(*name);
      if (it == groups[g].end()) {
        problems.push_back(fmt::format("{}: case {}: unknown {} \"{}\"", loc, c.id, singular, *name));
        return;
      }
      ov.insert(ov.end(), it->second.begin(), it->second.end());
    }
    ov.insert(ov.end(), own.begin(), own.end());
    c.overrides = ov;
    s.cases.push_back(std::move(c));
  };
  if (const auto* arr = t["cases"].as_array()) {
    for (const auto& e : *arr) {
      const auto* ct = e.as_table();
      if (!ct) {
        problems.push_back(fmt::format("{}: cases: expected [[cases]] tables", where(path, e)));
        continue;
      }
      StudyCase c;
      c.id = (*ct)["id"].value_or(std::string());
      c.subject = (*ct)["subject"].value_or(std::string());
      c.aerosol = (*ct)["aerosol"].value_or(std::string());
      c.breathing = (*ct)["breathing"].value_or(std::string());
      if (c.id.empty()) {
        problems.push_back(fmt::format("{}: cases: every case needs an id", where(path, e)));
        continue;
      }
      add_case(c, string_list(ct->get("set"), path, "cases.set", problems), where(path, e));
    }
  } else {
    for (const auto& [sn, _s] : groups["subjects"])
      for (const auto& [an, _a] : groups["aerosols"])
        for (const auto& [bn, _b] : groups["breathing"]) {
          StudyCase c;
          c.subject = sn;
          c.aerosol = an;
          c.breathing = bn;
          for (const auto& part : {sn, an, bn})
            if (!part.empty()) c.id += (c.id.empty() ? "" : "_") + part;
          if (c.id.empty()) c.id = "case";
          add_case(c, {}, path);
        }
  }
  std::set<std::string> ids;
  for (const auto& c : s.cases)
    if (!ids.insert(c.id).second) problems.push_back(fmt::format("{}: case id \"{}\" appears twice", path, c.id));
  if (s.cases.empty() && problems.empty()) problems.push_back(fmt::format("{}: the study has no cases", path));
  // Validate every case before anything runs.
  if (problems.empty())
    for (const auto& c : s.cases) {
      try {
        config::load_case(s.base_case, c.overrides);
      } catch (const InputError& e) {
        problems.push_back(fmt::format("{}: case {}: {}", path, c.id, e.what()));
      }
    }
  if (!problems.empty()) {
    std::string msg = fmt::format("invalid study ({} problem{}):", problems.size(), problems.size() == 1 ? "" : "s");
    for (const auto& p : problems) msg += "\n  " + p;
    throw InputError(msg);
  }
  return s;
}

nlohmann::json run_study(const Study& study, const StudyRunInfo& info) {
  if (mpi::is_root()) ensure_directory(info.out_dir);
  mpi::barrier();
  const fs::path out(info.out_dir);
  Stopwatch sw;
  // Cases round robin over ranks; each case runs whole on one rank (no particle split).
  for (std::size_t i = 0; i < study.cases.size(); ++i) {
    if (int(i % std::size_t(mpi::size())) != mpi::rank()) continue;
    const auto& c = study.cases[i];
    auto ov = c.overrides;
    ov.insert(ov.end(), info.overrides.begin(), info.overrides.end());
    ov.push_back("run.name=\"" + c.id + "\"");
    const auto cfg = config::load_case(study.base_case, ov);
    RunInfo ri;
    ri.out_dir = (out / c.id).string();
    ri.threads = info.threads;
    ri.quiet = true;
    ri.command = "study";
    ri.split_particles = false;
    spdlog::info("study {}: case {} ({} of {}) on rank {}", study.name, c.id, i + 1, study.cases.size(), mpi::rank());
    // A failing case does not stop the others: its error is written next to its outputs and reported
    // in the study summary.
    try {
      run_pipeline(cfg, LastStage::All, ri);
    } catch (const std::exception& e) {
      spdlog::error("study {}: case {} failed: {}", study.name, c.id, e.what());
      ensure_directory(ri.out_dir);
      write_file_atomic(fs::path(ri.out_dir) / "error.txt", std::string(e.what()) + "\n");
    }
  }
  mpi::barrier();
  if (!mpi::is_root()) return {};

  std::vector<CaseRow> rows;
  nlohmann::json page;
  page["name"] = study.name;
  page["cases"] = nlohmann::json::array();
  nlohmann::json failed = nlohmann::json::array();
  for (const auto& c : study.cases) {
    std::ifstream in(out / c.id / "summary.json");
    if (!in.good() || fs::exists(out / c.id / "error.txt")) {
      std::ifstream err(out / c.id / "error.txt");
      std::stringstream ss;
      ss << err.rdbuf();
      failed.push_back({{"id", c.id}, {"error", ss.str().empty() ? std::string("no summary.json") : ss.str()}});
      continue;
    }
    rows.push_back({c, nlohmann::json::parse(in)});
    const auto& j = rows.back().summary;
    nlohmann::json r = {{"id", c.id}, {"subject", c.subject}, {"aerosol", c.aerosol}, {"breathing", c.breathing}};
    for (const char* k : {"mouth_throat", "airways", "alveolar", "exhaled", "airborne"}) r[k] = j["mass_balance"][k];
    r["cadf"] = j["deposition"]["cadf"];
    double tv = 0;
    for (const std::string& l : kLobes) tv += num(j, {"subject", "lobes", l.c_str(), "gas_volume_mL"});
    for (const std::string& l : kLobes) {
      r["lobes"][l] = j["deposition"]["lobes"][l];
      r["volume"][l] = num(j, {"subject", "lobes", l.c_str(), "gas_volume_mL"}) / tv;
    }
    r["cp"] = j["deposition"]["central_peripheral"];
    page["cases"].push_back(r);
    if (j["deposition"].contains("region") && j["deposition"]["region"].is_object())
      page["region_cases"].push_back({{"id", c.id}, {"region", j["deposition"]["region"]["region"]["normalised"]},
                                      {"rest", j["deposition"]["region"]["rest"]["normalised"]}});
  }
  nlohmann::json summary;
  summary["study"] = study.name;
  summary["cases"] = page["cases"];
  summary["failed_cases"] = failed;
  page["failed"] = failed;
  summary["wall_time_s"] = sw.seconds();
  summary["ranks"] = mpi::size();
  if (!study.measured.empty()) {
    const auto ref = read_reference_fractions(study.measured);
    std::vector<analysis::ComparisonPoint> pts;
    std::set<std::string> known;
    for (const auto& r : rows) known.insert(r.c.id);
    for (const auto& m : ref) {
      if (!known.count(m.case_id)) continue;
      const auto& j = std::find_if(rows.begin(), rows.end(), [&](const CaseRow& r) { return r.c.id == m.case_id; })->summary;
      LD_CHECK_INPUT(j["regions"].contains(m.region), "{}: region \"{}\" is not a known region name", study.measured, m.region);
      if (j["regions"][m.region].is_null()) continue;
      pts.push_back({m.case_id, m.region, j["regions"][m.region].get<double>(), m.fraction});
    }
    LD_CHECK_INPUT(!pts.empty(), "{}: no measured row matches a case of the study", study.measured);
    const auto metrics = analysis::compare(pts);
    summary["metrics"] = metrics_json(metrics);
    nlohmann::json mp;
    for (const auto& p : metrics.points) mp.push_back({{"case", p.case_id}, {"region", p.region}, {"predicted", p.predicted}, {"measured", p.measured}});
    page["metrics"] = {{"pearson", std::isfinite(metrics.pearson) ? nlohmann::json(metrics.pearson) : nlohmann::json(nullptr)}, {"points", mp}};
    write_file_atomic(out / "metrics.csv", metrics_csv(metrics));
  }
  write_file_atomic(out / "study_summary.csv", summary_csv(rows));
  write_file_atomic(out / "study_summary.json", summary.dump(2) + "\n");
  write_file_atomic(out / "study_report.html", study_html("lungdose study: " + study.name, page, kStudyJs));
  spdlog::info("study {}: {} cases in {:.1f} s, summary in {}", study.name, rows.size(), sw.seconds(), out.string());
  if (!failed.empty()) spdlog::warn("study {}: {} case(s) failed: see study_summary.json", study.name, failed.size());
  return summary;
}

SweepParameter parse_sweep_parameter(const std::string& text) {
  const auto eq = text.find('=');
  LD_CHECK_INPUT(eq != std::string::npos && eq > 0, "--param {}: expected KEY=v1,v2,... or KEY=start:stop:count[:log]", text);
  SweepParameter p;
  p.key = text.substr(0, eq);
  const std::string spec = text.substr(eq + 1);
  auto to_num = [&](const std::string& t) {
    try {
      std::size_t used = 0;
      const double v = std::stod(t, &used);
      if (used != t.size() || !std::isfinite(v)) throw std::invalid_argument(t);
      return v;
    } catch (const std::exception&) {
      throw InputError(fmt::format("--param {}: \"{}\" is not a number", text, t));
    }
  };
  if (spec.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(spec);
    for (std::string part; std::getline(ss, part, ':');) parts.push_back(part);
    LD_CHECK_INPUT(parts.size() == 3 || (parts.size() == 4 && parts[3] == "log"),
                   "--param {}: a range is start:stop:count or start:stop:count:log", text);
    const double a = to_num(parts[0]), b = to_num(parts[1]), n = to_num(parts[2]);
    LD_CHECK_INPUT(n >= 1 && n == std::floor(n) && n <= 1000, "--param {}: count = {} must be an integer in [1, 1000]", text, n);
    const bool log = parts.size() == 4;
    LD_CHECK_INPUT(!log || (a > 0 && b > 0), "--param {}: a log range needs start and stop > 0", text);
    for (int i = 0; i < int(n); ++i) {
      const double f = n == 1 ? 0.0 : double(i) / (n - 1);
      p.values.push_back(log ? std::exp(std::log(a) + f * (std::log(b) - std::log(a))) : a + f * (b - a));
    }
  } else {
    std::stringstream ss(spec);
    for (std::string part; std::getline(ss, part, ',');)
      if (!part.empty()) p.values.push_back(to_num(part));
  }
  LD_CHECK_INPUT(!p.values.empty(), "--param {}: the range of values is empty", text);
  return p;
}

namespace {
// Regional deposition fits of ICRP 66 (Hinds 1999, eqs. 11.1-11.5; nose breathing, averaged over
// activity levels): tracheobronchial and alveolar fractions of the inhaled particles vs diameter.
// Data: data/reference/hinds_icrp66_fits.csv.
const double kHindsD[] = {0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 3, 3.1, 4, 5, 5.7, 6, 7, 8, 10};
const double kHindsTB[] = {0.2506, 0.1655, 0.0678, 0.0266, 0.0085, 0.0071, 0.0272, 0.0565, 0.0605,
                           0.0602, 0.0540, 0.0450, 0.0389, 0.0365, 0.0293, 0.0235, 0.0152};
const double kHindsAL[] = {0.4240, 0.4805, 0.3075, 0.1420, 0.0623, 0.0819, 0.1217, 0.1194, 0.0955,
                           0.0931, 0.0740, 0.0575, 0.0485, 0.0452, 0.0359, 0.0289, 0.0193};

const char* kSweepJs = R"JS(
const c = document.getElementById('content');
function el(tag, html) { const e = document.createElement(tag); if (html) e.innerHTML = html; c.appendChild(e); return e; }
function plot(title, traces, layout) {
  el('h2', title); const d = el('div'); d.className = 'plot';
  Plotly.newPlot(d, traces, Object.assign({margin: {t: 20}}, layout || {}), {responsive: true});
}
const P = DATA.params, pts = DATA.points;
const groups = {};
for (const p of pts) { const g = P.length > 1 ? P[1].key + ' = ' + p.values[1] : ''; (groups[g] = groups[g] || []).push(p); }
const logx = P[0].key === 'aerosol.mmad_um' ? 'log' : 'linear';
for (const [k, label] of [['airways', 'Tracheobronchial (conducting airways)'], ['alveolar', 'Alveolar'],
                          ['mouth_throat', 'Mouth-throat'], ['deposited', 'Total deposited'], ['exhaled', 'Exhaled']]) {
  const traces = Object.entries(groups).map(([g, ps]) => ({type: 'scatter', mode: 'lines+markers', name: 'lungdose ' + g,
      x: ps.map(p => p.values[0]), y: ps.map(p => p[k])}));
  if (DATA.hinds && (k === 'airways' || k === 'alveolar'))
    traces.push({type: 'scatter', mode: 'lines', line: {dash: 'dash'}, name: 'ICRP 66 fit (Hinds 1999, nose breathing)',
                 x: DATA.hinds.d_um, y: k === 'airways' ? DATA.hinds.tb : DATA.hinds.al});
  plot(label + ' deposition (fraction of inhaled) vs ' + P[0].key, traces,
       {xaxis: {title: P[0].key, type: logx}, yaxis: {title: 'fraction of inhaled mass'}});
}
el('p', 'The ICRP 66 curves are averages for nose breathing; lungdose simulates mouth breathing with a mouthpiece, ' +
   'so the mouth-throat filter removes fewer large particles than the nose and more of them reach the tracheobronchial ' +
   'and alveolar regions. Compare the trends with size, not the levels.');
)JS";
}  // namespace

nlohmann::json run_sweep(const std::string& case_path, const std::vector<SweepParameter>& params, const StudyRunInfo& info) {
  LD_CHECK_INPUT(!params.empty() && params.size() <= 2, "sweep: give one or two --param (got {})", params.size());
  Study study;
  study.name = "sweep";
  study.base_case = case_path;
  std::vector<std::vector<double>> grid;
  for (double a : params[0].values) {
    if (params.size() == 1) grid.push_back({a});
    else
      for (double b : params[1].values) grid.push_back({a, b});
  }
  std::vector<std::string> problems;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    StudyCase c;
    c.id = fmt::format("p{:03d}", i);
    for (std::size_t k = 0; k < params.size(); ++k) c.overrides.push_back(fmt::format("{}={}", params[k].key, grid[i][k]));
    try {
      auto ov = c.overrides;
      ov.insert(ov.end(), info.overrides.begin(), info.overrides.end());
      config::load_case(case_path, ov);
    } catch (const InputError& e) {
      problems.push_back(fmt::format("sweep point {}: {}", c.id, e.what()));
    }
    study.cases.push_back(c);
  }
  if (!problems.empty()) {
    std::string msg = "invalid sweep:";
    for (const auto& p : problems) msg += "\n  " + p;
    throw InputError(msg);
  }
  const auto summary = run_study(study, info);
  if (!mpi::is_root()) return summary;
  const fs::path out(info.out_dir);
  std::string csv;
  for (const auto& p : params) csv += p.key + ",";
  csv += "mouth_throat,airways,alveolar,lungs,deposited,exhaled,airborne,cadf\n";
  nlohmann::json page;
  for (const auto& p : params) page["params"].push_back({{"key", p.key}, {"values", p.values}});
  for (std::size_t i = 0; i < grid.size(); ++i) {
    std::ifstream in(out / study.cases[i].id / "summary.json");
    if (!in.good()) continue;  // a failed point is listed in study_summary.json
    const auto j = nlohmann::json::parse(in);
    nlohmann::json pt = {{"id", study.cases[i].id}, {"values", grid[i]}};
    for (double v : grid[i]) csv += fmt::format("{:.6g},", v);
    for (const char* k : {"mouth_throat", "airways", "alveolar", "lungs", "deposited", "exhaled", "airborne"}) {
      const double v = num(j, {"mass_balance", k});
      pt[k] = v;
      csv += csv_num(v) + ",";
    }
    csv += csv_num(num(j, {"deposition", "cadf"})) + "\n";
    page["points"].push_back(pt);
  }
  if (params[0].key == "aerosol.mmad_um") {
    page["hinds"] = {{"d_um", std::vector<double>(std::begin(kHindsD), std::end(kHindsD))},
                     {"tb", std::vector<double>(std::begin(kHindsTB), std::end(kHindsTB))},
                     {"al", std::vector<double>(std::begin(kHindsAL), std::end(kHindsAL))}};
  }
  write_file_atomic(out / "sweep.csv", csv);
  write_file_atomic(out / "sweep_report.html", study_html("lungdose sweep", page, kSweepJs));
  nlohmann::json result = summary;
  result["points"] = page["points"];
  return result;
}

}  // namespace lungdose::io
