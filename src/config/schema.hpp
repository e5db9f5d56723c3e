#pragma once
/// The case-file schema: every stage's key table (declared next to its options struct, see
/// core/option_spec.hpp) for its member of CaseConfig, in the order docs/config.md lists them.
/// docs/config.md (`lungdose config --markdown`) and the default case (`config --default`) are
/// generated from it.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "config/case_config.hpp"
#include "core/option_spec.hpp"

namespace lungdose::config {

using spec::Kind;
using spec::Value;
using CaseKey = spec::Key<CaseConfig>;
using CaseTable = spec::Table<CaseConfig>;

/// The full case schema (built once).
const CaseTable& case_schema();
/// The default case: every stage's default-constructed options (the defaults of every key).
const CaseConfig& default_options();
/// Copy what one key sets into more than one stage (the carrier gas, particles.air_*, is also the
/// aerosol stage's).
void link_stages(CaseConfig& c);

/// Sections of the schema (first part of the dotted key), in order of first appearance.
std::vector<std::string> sections(const CaseTable& t);

/// The keys of the [run] section (RunOptions).
const spec::Table<RunOptions>& run_option_keys();

// --- Sections still declared here (a key with an explicit default; write-only) --------------------
using KeySpec = CaseKey;
using RealField = std::function<double&(CaseConfig&)>;
KeySpec real_key(std::string key, std::string_view unit, double si_factor, double min, double max, double def,
                 std::string doc, RealField field);
/// Same with an exclusive lower bound (value must be > min).
KeySpec positive_key(std::string key, std::string_view unit, double si_factor, double max, double def, std::string doc,
                     RealField field);
KeySpec int_key(std::string key, std::int64_t min, std::int64_t max, std::int64_t def, std::string doc,
                std::function<void(CaseConfig&, std::int64_t)> set);
KeySpec bool_key(std::string key, bool def, std::string doc, std::function<bool&(CaseConfig&)> field);
KeySpec string_key(std::string key, std::string def, std::string doc, std::function<std::string&(CaseConfig&)> field);
KeySpec choice_key(std::string key, std::vector<std::string> choices, std::string def, std::string doc,
                   std::function<void(CaseConfig&, int index)> set);
using Schema = CaseTable;
void add_subject_keys(Schema& s);
void add_tree_keys(Schema& s);
void add_flow_keys(Schema& s);
void add_aerosol_keys(Schema& s);
void add_particles_keys(Schema& s);
void add_analysis_keys(Schema& s);

}  // namespace lungdose::config
