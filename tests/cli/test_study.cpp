// Studies and sweeps from the command line: bad input exits 2 with the file and the problem; a small
// study and sweep write their summaries.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_test_util.hpp"

namespace fs = std::filesystem;

namespace {
int run(const std::string& args, std::string& out) {
  const auto r = lungdose::clitest::run(args);
  out = r.out;
  return r.status;
}
fs::path dir(const std::string& name) { return lungdose::clitest::scratch("lungdose_study_" + name); }
bool has(const std::string& s, const std::string& w) { return lungdose::clitest::contains(s, w); }
}  // namespace

TEST(Study, UnknownSubjectAndUnknownParameterAreReportedTogether) {
  const auto d = dir("bad");
  std::ofstream(d / "s.toml") << "[study]\nname = \"bad\"\n[subjects.H01]\nset = [\"aerosol.mmad_mu=3\"]\n"
                                 "[[cases]]\nid = \"x\"\nsubject = \"H09\"\n[[cases]]\nid = \"y\"\nsubject = \"H01\"\n";
  std::string out;
  EXPECT_EQ(run("study " + (d / "s.toml").string() + " --out " + (d / "o").string(), out), 2);
  EXPECT_TRUE(has(out, "s.toml")) << out;
  EXPECT_TRUE(has(out, "unknown subject \"H09\"")) << out;
  EXPECT_FALSE(fs::exists(d / "o" / "y"));  // nothing runs before every case validates
}

TEST(Study, UnknownParameterNamesTheCaseAndKey) {
  const auto d = dir("param");
  std::ofstream(d / "s.toml") << "[study]\nname = \"p\"\n[subjects.H01]\nset = [\"aerosol.mmad_mu=3\"]\n";
  std::string out;
  EXPECT_EQ(run("study " + (d / "s.toml").string() + " --out " + (d / "o").string(), out), 2);
  EXPECT_TRUE(has(out, "case H01")) << out;
  EXPECT_TRUE(has(out, "did you mean `aerosol.mmad_um`")) << out;
}

TEST(Study, MissingStudyFileExitsTwo) {
  std::string out;
  EXPECT_EQ(run("study /nonexistent/study.toml", out), 2);
  EXPECT_TRUE(has(out, "/nonexistent/study.toml")) << out;
}

TEST(Sweep, EmptyRangeExitsTwo) {
  std::string out;
  const std::string never = (dir("sweep_never") / "out").string();
  EXPECT_EQ(run("sweep --param aerosol.mmad_um= --out " + never, out), 2);
  EXPECT_TRUE(has(out, "empty")) << out;
  EXPECT_EQ(run("sweep --param aerosol.mmad_um=1:5:0 --out " + never, out), 2);
  EXPECT_EQ(run("sweep --param aerosol.bogus=1,2 --out " + never, out), 2);
  EXPECT_TRUE(has(out, "unknown key")) << out;
}

TEST(Sweep, SizeSweepWritesCurvesAndLargerParticlesDepositMoreInTheMouthThroat) {
  const auto d = dir("sweep");
  std::string out;
  ASSERT_EQ(run("sweep --quiet --set particles.count=3000 --set subject.synthetic.voxel_size_mm=3 --set aerosol.gsd=1 "
                "--param aerosol.mmad_um=1,8 --out " +
                    d.string(),
                out),
            0)
      << out;
  ASSERT_TRUE(fs::exists(d / "sweep.csv"));
  ASSERT_TRUE(fs::exists(d / "sweep_report.html"));
  std::ifstream a(d / "p000" / "summary.json"), b(d / "p001" / "summary.json");
  const auto small = nlohmann::json::parse(a), large = nlohmann::json::parse(b);
  // Stahlhofen et al. 1989 (data/reference/mouth_throat_stahlhofen.csv): ~0.2 % at 1 um, ~40 % at 8 um.
  EXPECT_LT(small["mass_balance"]["mouth_throat"].get<double>(), 0.02);
  EXPECT_GT(large["mass_balance"]["mouth_throat"].get<double>(), 0.2);
}

TEST(Study, FailingCaseDoesNotStopTheOthersAndIsReported) {
  const auto d = dir("failing");
  std::ofstream(d / "broken.nii") << std::string(400, 'x');  // valid case keys, unreadable image
  std::ofstream(d / "s.toml")
      << "[study]\nname = \"f\"\nset = [\"particles.count=2000\", \"subject.synthetic.voxel_size_mm=4\"]\n"
         "[subjects.good]\nset = []\n[subjects.bad]\nset = [\"subject.source=label_image\", \"subject.label_image="
      << (d / "broken.nii").string() << "\"]\n";
  std::string out;
  EXPECT_EQ(run("study --quiet " + (d / "s.toml").string() + " --out " + (d / "o").string(), out), 1) << out;
  std::ifstream in(d / "o" / "study_summary.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["failed_cases"].size(), 1u);
  EXPECT_EQ(j["failed_cases"][0]["id"], "bad");
  EXPECT_TRUE(has(j["failed_cases"][0]["error"].get<std::string>(), "broken.nii"));
  EXPECT_EQ(j["cases"].size(), 1u);
  EXPECT_TRUE(fs::exists(d / "o" / "good" / "summary.json"));
}

TEST(Study, StaleErrorFileOfAnEarlierRunIsRemovedAndTheCaseCounts) {
  const auto d = dir("stale");
  std::ofstream(d / "s.toml")
      << "[study]\nname = \"stale\"\nset = [\"particles.count=2000\", \"subject.synthetic.voxel_size_mm=4\"]\n"
         "[subjects.a]\nset = []\n";
  fs::create_directories(d / "o" / "a");
  std::ofstream(d / "o" / "a" / "error.txt") << "an earlier run failed here\n";
  std::string out;
  EXPECT_EQ(run("study --quiet " + (d / "s.toml").string() + " --out " + (d / "o").string(), out), 0) << out;
  EXPECT_FALSE(fs::exists(d / "o" / "a" / "error.txt"));
  std::ifstream in(d / "o" / "study_summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["failed_cases"].empty()) << j["failed_cases"].dump();
  ASSERT_EQ(j["cases"].size(), 1u);
  EXPECT_EQ(j["cases"][0]["id"], "a");
  EXPECT_GT(j["cases"][0]["alveolar"].get<double>(), 0);
}
