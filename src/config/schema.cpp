#include "config/schema.hpp"

#include <algorithm>

namespace lungdose::config {

const spec::Table<RunOptions>& run_option_keys() {
  static const auto table = [] {
    spec::Table<RunOptions> t;
    t.text("run.name", &RunOptions::name, "Case name, used in reports and output folder names");
    t.integer("run.seed", 0, std::int64_t(1) << 62, &RunOptions::seed,
              "Master seed of every random stream; the same seed gives identical results on any thread or rank count");
    return t;
  }();
  return table;
}

const CaseTable& case_schema() {
  static const CaseTable schema = [] {
    CaseTable s;
    s.include(run_option_keys(), &CaseConfig::run);
    add_subject_keys(s);
    add_tree_keys(s);
    s.include(flow::option_keys(), &CaseConfig::flow);
    add_aerosol_keys(s);
    add_particles_keys(s);
    add_analysis_keys(s);
    return s;
  }();
  return schema;
}

const CaseConfig& default_options() {
  static const CaseConfig c;
  return c;
}

void link_stages(CaseConfig& c) { c.aerosol.air = c.particles.air; }

std::vector<std::string> sections(const CaseTable& t) {
  std::vector<std::string> out;
  for (const auto& k : t.keys) {
    const auto s = k.name.substr(0, k.name.find('.'));
    if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
  }
  return out;
}

// --- Sections still declared here ------------------------------------------------------------------

namespace {
KeySpec old_key(std::string key, Kind kind, Value def, std::string doc) {
  KeySpec k;
  k.name = std::move(key);
  k.kind = kind;
  k.doc = std::move(doc);
  k.write_only_default = std::move(def);
  return k;
}
}  // namespace

KeySpec real_key(std::string key, std::string_view unit, double si_factor, double min, double max, double def,
                 std::string doc, RealField field) {
  KeySpec k = old_key(std::move(key), Kind::Real, def, std::move(doc));
  k.unit = spec::Unit{unit, "", si_factor, ""};
  k.range = spec::closed(min, max);
  k.set = [field = std::move(field), si_factor](CaseConfig& c, const Value& v) {
    field(c) = std::get<double>(v) * si_factor;
  };
  return k;
}

KeySpec positive_key(std::string key, std::string_view unit, double si_factor, double max, double def, std::string doc,
                     RealField field) {
  auto k = real_key(std::move(key), unit, si_factor, 0.0, max, def, std::move(doc), std::move(field));
  k.range.lo_open = true;
  return k;
}

KeySpec int_key(std::string key, std::int64_t min, std::int64_t max, std::int64_t def, std::string doc,
                std::function<void(CaseConfig&, std::int64_t)> set) {
  KeySpec k = old_key(std::move(key), Kind::Integer, def, std::move(doc));
  k.int_lo = min;
  k.int_hi = max;
  k.set = [set = std::move(set)](CaseConfig& c, const Value& v) { set(c, std::get<std::int64_t>(v)); };
  return k;
}

KeySpec bool_key(std::string key, bool def, std::string doc, std::function<bool&(CaseConfig&)> field) {
  KeySpec k = old_key(std::move(key), Kind::Boolean, def, std::move(doc));
  k.set = [field = std::move(field)](CaseConfig& c, const Value& v) { field(c) = std::get<bool>(v); };
  return k;
}

KeySpec string_key(std::string key, std::string def, std::string doc, std::function<std::string&(CaseConfig&)> field) {
  KeySpec k = old_key(std::move(key), Kind::String, std::move(def), std::move(doc));
  k.set = [field = std::move(field)](CaseConfig& c, const Value& v) { field(c) = std::get<std::string>(v); };
  return k;
}

KeySpec choice_key(std::string key, std::vector<std::string> choices, std::string def, std::string doc,
                   std::function<void(CaseConfig&, int index)> set) {
  KeySpec k = old_key(std::move(key), Kind::Choice, std::move(def), std::move(doc));
  k.choices = std::move(choices);
  k.set = [set = std::move(set), choices = k.choices](CaseConfig& c, const Value& v) {
    const auto& s = std::get<std::string>(v);
    const auto it = std::find(choices.begin(), choices.end(), s);
    set(c, int(it - choices.begin()));
  };
  return k;
}

}  // namespace lungdose::config
