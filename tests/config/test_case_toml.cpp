// config::case_toml and config::schema_json: the TOML writing and schema listing the Python module uses.
#include <gtest/gtest.h>

#include "config/load.hpp"
#include "config/schema.hpp"

namespace lungdose::config {

TEST(CaseToml, LoadingTheWrittenCaseGivesTheSameCase) {
  const auto cfg = load_case("", {"aerosol.mmad_um=0.30000000000000004", "particles.count=1234",
                                  R"(run.name="a \"quoted\" name with a \\ backslash")", "breathing.tidal_volume_mL=750"});
  const auto text = case_toml(cfg);
  const auto again = load_case_text(text, "written.toml");
  EXPECT_EQ(again.as_written, cfg.as_written);
  EXPECT_EQ(again.resolved_si, cfg.resolved_si);
  EXPECT_EQ(again.run.name, R"(a "quoted" name with a \ backslash)");
  EXPECT_EQ(again.aerosol.mmad, cfg.aerosol.mmad);  // shortest round-trip number text: bitwise
}

TEST(CaseToml, DefaultCaseIsTheCaseOfEveryDefault) {
  const auto defaults = default_case();
  EXPECT_EQ(load_case_text(case_toml(defaults), "x").as_written, defaults.as_written);
  EXPECT_EQ(load_case_text(default_case_toml(), "x").as_written, defaults.as_written);
}

TEST(SchemaJson, ListsEveryKeyWithTypeUnitRangeAndDefault) {
  const auto j = schema_json();
  const auto& schema = case_schema();
  ASSERT_EQ(j.size(), schema.keys.size());
  const auto defaults = default_case();
  for (std::size_t i = 0; i < j.size(); ++i) {
    const auto& k = schema.keys[i];
    EXPECT_EQ(j[i]["key"], k.name);
    EXPECT_EQ(j[i]["unit"], std::string(k.unit.symbol));
    EXPECT_EQ(j[i]["doc"], k.doc);
    // The default as listed equals the default case's value as written.
    const nlohmann::json* node = &defaults.as_written;
    std::size_t start = 0;
    for (auto dot = k.name.find('.'); ; dot = k.name.find('.', start)) {
      node = &(*node)[k.name.substr(start, dot == std::string::npos ? std::string::npos : dot - start)];
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    EXPECT_EQ(j[i]["default"], *node) << k.name;
  }
  const auto mmad = std::find_if(j.begin(), j.end(), [](const auto& e) { return e["key"] == "aerosol.mmad_um"; });
  ASSERT_NE(mmad, j.end());
  EXPECT_EQ((*mmad)["type"], "number");
  EXPECT_EQ((*mmad)["min"], 0.01);
  EXPECT_EQ((*mmad)["max"], 50.0);
  EXPECT_EQ((*mmad)["range"], "[0.01, 50]");
}

}  // namespace lungdose::config
