#pragma once
/// Readers of the input tables a case may name (the physics stages take their data, not files):
///  - breathing.table_file: trachea flow over time, CSV `time_s,flow_mL_per_s`;
///  - flow.cluster_field_file: per-cluster mechanics multipliers, CSV `cluster_id,E_factor[,eta_factor]`;
///  - aerosol.size_table: a discrete size distribution, CSV with columns `diameter_um`, `mass_fraction`;
///  - particles.bifurcation_table: carinal impaction probabilities, CSV with columns `stokes`,
///    `angle_deg`, `probability` on a full grid.
/// Every parser converts to SI and throws InputError "source:line: reason" naming the column and value.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "aerosol/options.hpp"
#include "config/case_config.hpp"
#include "flow/options.hpp"
#include "particles/options.hpp"

namespace lungdose::io {

/// Breathing table: header `time_s,flow_mL_per_s`, '#' comment lines; time [s] strictly increasing,
/// flow converted to [m^3/s]. At least 2 rows.
void parse_breathing_table(std::string_view text, const std::string& source, std::vector<double>& time,
                           std::vector<double>& flow);

/// Cluster field file: header `cluster_id,E_factor` or `cluster_id,E_factor,eta_factor`, '#' comment
/// lines; ids in [0, cluster_count); factors > 0. Clusters not listed keep 1.
void parse_cluster_field(std::string_view text, const std::string& source, std::int32_t cluster_count,
                         std::vector<double>& elastance_factor, std::vector<double>& damping_factor);

/// Size table: a header naming the columns `diameter_um` (aerodynamic diameter [um]) and
/// `mass_fraction` (non-negative weights; the aerosol stage normalises them), '#' starts a comment.
/// The table passes aerosol::check_size_table.
aerosol::SizeTable parse_size_table(std::string_view text, std::string_view source);

/// Impaction table: header columns `stokes`, `angle_deg`, `probability` ('#' comments), one row per
/// point of a full rectangular grid (any order). Missing columns, bad numbers, a probability outside
/// [0, 1], a negative Stokes number, an angle outside [0, 90] deg, duplicates or an incomplete grid
/// are InputErrors. The table passes particles::check_impaction_table.
particles::ImpactionTable parse_impaction_table(std::string_view text, std::string_view source);

/// Read and parse one file (read_text_file's messages when it cannot be read).
aerosol::SizeTable read_size_table(const std::filesystem::path& path);
particles::ImpactionTable read_impaction_table(const std::filesystem::path& path);

/// Fill the data of the tables the case names and the stages need, from their files (paths as the
/// case loader resolved them): the breathing table, the size table, the impaction table. Tables
/// already present are kept.
void load_case_tables(config::CaseConfig& cfg);

/// Fill the per-cluster factors from flow.cluster_field_file (needs the tree's cluster count), unless
/// none is named or the factors are already present.
void load_cluster_field(flow::FlowOptions& flow, std::int32_t cluster_count);

}  // namespace lungdose::io
