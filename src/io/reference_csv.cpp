#include "io/reference_csv.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "core/error.hpp"
#include "io/csv.hpp"

namespace lungdose::io {


std::vector<analysis::ReferenceFraction> parse_reference_fractions(std::string_view text, const std::string& source) {
  std::vector<analysis::ReferenceFraction> rows;
  std::vector<std::string> problems;
  int col_case = -1, col_region = -1, col_value = -1;
  double scale = 1;
  std::size_t header_fields = 0;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos <= text.size()) {
    const auto end = text.find('\n', pos);
    const auto line = text.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos);
    pos = end == std::string_view::npos ? text.size() + 1 : end + 1;
    ++line_no;
    const auto t = trim_field(line);
    if (t.empty() || t[0] == '#') continue;
    const auto fields = split_csv_line(line);
    if (col_case < 0 && col_region < 0 && col_value < 0 && header_fields == 0) {
      header_fields = fields.size();
      for (int i = 0; i < int(fields.size()); ++i) {
        if (fields[std::size_t(i)] == "case") col_case = i;
        if (fields[std::size_t(i)] == "region") col_region = i;
        if (fields[std::size_t(i)] == "fraction") col_value = i;
      }
      if (col_value < 0)
        for (int i = 0; i < int(fields.size()); ++i)
          if (fields[std::size_t(i)] == "percent") {
            col_value = i;
            scale = 0.01;
          }
      for (const auto& [col, name] : {std::pair{col_case, "case"}, {col_region, "region"}, {col_value, "fraction"}})
        if (col < 0)
          problems.push_back(
              fmt::format("{}:{}: header has no column \"{}\" (need case, region, fraction)", source, line_no, name));
      if (!problems.empty()) break;
      continue;
    }
    if (fields.size() != header_fields) {
      problems.push_back(
          fmt::format("{}:{}: {} fields, the header has {}", source, line_no, fields.size(), header_fields));
      continue;
    }
    const auto& value = fields[std::size_t(col_value)];
    double v = 0;
    const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
    if (ec != std::errc() || ptr != value.data() + value.size() || !std::isfinite(v)) {
      problems.push_back(fmt::format("{}:{}: {} = \"{}\" is not a number", source, line_no,
                                     scale == 1 ? "fraction" : "percent", value));
      continue;
    }
    v *= scale;
    if (v < 0 || v > 1) {
      problems.push_back(scale == 1 ? fmt::format("{}:{}: fraction = {} is outside [0, 1]", source, line_no, value)
                                    : fmt::format("{}:{}: percent = {} is outside [0, 100] %", source, line_no, value));
      continue;
    }
    if (fields[std::size_t(col_case)].empty() || fields[std::size_t(col_region)].empty()) {
      problems.push_back(fmt::format("{}:{}: empty case or region", source, line_no));
      continue;
    }
    rows.push_back({fields[std::size_t(col_case)], fields[std::size_t(col_region)], v});
  }
  if (problems.empty() && header_fields == 0)
    problems.push_back(fmt::format("{}: no header line (need case, region, fraction)", source));
  if (!problems.empty()) {
    std::string msg;
    for (const auto& p : problems) msg += (msg.empty() ? "" : "\n") + p;
    throw InputError(msg);
  }
  return rows;
}

std::vector<analysis::ReferenceFraction> read_reference_fractions(const std::filesystem::path& path) {
  return parse_reference_fractions(read_text_file(path, "the measured fractions (measured)"), path.string());
}

nlohmann::json metrics_json(const analysis::ComparisonMetrics& m) {
  nlohmann::json j;
  j["units"] = "fractions [-]; error = predicted - measured (misattributed mass)";
  j["pearson"] = m.pearson;
  j["mean_absolute_error"] = m.mean_absolute_error;
  j["error"] = {{"n", m.error.n},   {"min", m.error.min}, {"q1", m.error.q1},  {"median", m.error.median},
                {"q3", m.error.q3}, {"max", m.error.max}, {"iqr", m.error.iqr}};
  auto points = nlohmann::json::array();
  for (const auto& p : m.points)
    points.push_back({{"case", p.case_id},
                      {"region", p.region},
                      {"predicted", p.predicted},
                      {"measured", p.measured},
                      {"error", p.error()}});
  j["points"] = points;
  return j;
}

std::string metrics_csv(const analysis::ComparisonMetrics& m) {
  std::string out = "case,region,predicted,measured,error\n";
  for (const auto& p : m.points)
    out += fmt::format("{},{},{},{},{}\n", p.case_id, p.region, p.predicted, p.measured, p.error());
  return out;
}

}  // namespace lungdose::io
