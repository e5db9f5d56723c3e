// Imported central airways through the command line: a centreline file with a cycle and a VTK file
// with a bad zlib stream end with exit 2 and the file name in the message, leaving no tree output;
// the Chaste subject 002 tree (real lobes, CT-derived centrelines) runs as published.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../io/vtk_test_writer.hpp"
#include "cli_test_util.hpp"

namespace fs = std::filesystem;

using lungdose::clitest::contains;
using lungdose::clitest::run;
using lungdose::clitest::scratch;
using lungdose::clitest::write_text;

namespace {

/// A synthetic-subject case whose central airways come from `file` (relative to the case).
std::string case_with(const std::string& file) {
  return "[subject.synthetic]\nvoxel_size_mm = 4\n[tree]\ncentral_airways = \"" + file + "\"\n";
}

/// No tree output and no temporary file in the output folder.
void expect_no_tree_output(const fs::path& out) {
  EXPECT_FALSE(fs::exists(out / "tree_stats.json"));
  EXPECT_FALSE(fs::exists(out / "tree.vtp"));
  if (!fs::exists(out)) return;
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

}  // namespace

TEST(CliCentrelines, ACycleExitsTwoNamingTheFile) {
  const auto d = scratch("lungdose_cli_centrelines_cycle");
  // Trachea 0-1, then a triangle 1-2-3-1: no tree.
  write_text(d / "cycle.json", R"({"length_unit": "mm",
    "nodes": [{"id": 0, "position": [0, 0, 200]}, {"id": 1, "position": [0, 0, 100]},
              {"id": 2, "position": [-30, 0, 80]}, {"id": 3, "position": [30, 0, 80]}],
    "edges": [{"from": 0, "to": 1, "radius": 9}, {"from": 1, "to": 2, "radius": 6},
              {"from": 2, "to": 3, "radius": 4}, {"from": 3, "to": 1, "radius": 6}]})");
  write_text(d / "case.toml", case_with("cycle.json"));
  const auto r = run("tree " + (d / "case.toml").string() + " --out " + (d / "out").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_TRUE(contains(r.out, (d / "cycle.json").string())) << r.out;
  EXPECT_TRUE(contains(r.out, "closes a cycle")) << r.out;
  expect_no_tree_output(d / "out");
}

TEST(CliCentrelines, ABadZlibStreamExitsTwoNamingTheFile) {
  const auto d = scratch("lungdose_cli_centrelines_zlib");
  // A compressed appended-raw PolyData line of 30 points with a point radius array, then one compressed
  // block damaged.
  using lungdose::testing::VtkWriteStyle;
  lungdose::testing::VtkTestWriter w({VtkWriteStyle::Format::AppendedRaw, false, true, 1 << 16, true});
  std::vector<double> xyz, r;
  std::vector<std::int64_t> conn, offs;
  for (int i = 0; i < 30; ++i) {
    xyz.insert(xyz.end(), {0.0, 0.0, 200.0 - 3 * i});
    r.push_back(9.0 - 0.1 * i);
    if (i > 0) conn.insert(conn.end(), {i - 1, i}), offs.push_back(std::int64_t(conn.size()));
  }
  std::string b = "  <PolyData>\n    <Piece NumberOfPoints=\"30\" NumberOfLines=\"29\">\n      <PointData>\n";
  b += w.data_array({"radius", 1, r});
  b += "      </PointData>\n      <Points>\n";
  b += w.data_array({"Points", 3, xyz});
  b += "      </Points>\n      <Lines>\n";
  b += w.data_array({"connectivity", 1, conn});
  b += w.data_array({"offsets", 1, offs});
  b += "      </Lines>\n    </Piece>\n  </PolyData>\n";
  std::string text = w.file("PolyData", b);
  const auto start = text.find('_', text.find("<AppendedData")) + 1 + 16;  // radius: 16-byte header, then zlib
  for (int i = 4; i < 12; ++i) text[start + i] = char(0x5A ^ text[start + i]);
  write_text(d / "airways.vtp", text);
  write_text(d / "case.toml", case_with("airways.vtp"));
  const auto res = run("tree " + (d / "case.toml").string() + " --out " + (d / "out").string());
  EXPECT_EQ(res.status, 2) << res.out;
  EXPECT_TRUE(contains(res.out, (d / "airways.vtp").string())) << res.out;
  EXPECT_TRUE(contains(res.out, "bad zlib stream")) << res.out;
  EXPECT_TRUE(contains(res.out, "DataArray \"radius\"")) << res.out;
  expect_no_tree_output(d / "out");
}

TEST(CliCentrelines, TheChasteTreeRunsAsPublished) {
  // data/cases/chaste_subject002.toml: the five Chaste lobes (surfaces) with the subject's CT-derived
  // centrelines (appended base64 VTK). 165 airways after merging chains; CT noise lowers a few radii.
  const auto d = scratch("lungdose_cli_centrelines_chaste");
  const auto r =
      run("tree " + std::string(LUNGDOSE_SOURCE_DIR) + "/data/cases/chaste_subject002.toml --out " + d.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "central airways had a median radius larger than their parent's")) << r.out;
  std::ifstream in(d / "tree_stats.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["central_airways"].get<int>(), 165);
  const auto& imp = j["central"]["import"];
  EXPECT_EQ(imp["points"].get<int>(), 12065);
  EXPECT_EQ(imp["segments"].get<int>(), 12064);
  EXPECT_EQ(imp["airways"].get<int>(), 165);
  EXPECT_GT(imp["radii_adjusted"].get<int>(), 0);
  EXPECT_LT(imp["largest_child_radius_ratio"].get<double>(), 1.5);
  EXPECT_TRUE(contains(j["central"]["source"].get<std::string>(), "TestSubject002MajorAirways.vtu"));
  for (const char* lobe : {"RUL", "RML", "RLL", "LUL", "LLL"})
    EXPECT_GT(j["clusters_per_lobe"][lobe].get<int>(), 1000) << lobe;
  fs::remove_all(d);
}
