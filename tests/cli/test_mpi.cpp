// Distributed runs (Open MPI): particles of a case split over ranks, and cases of a study spread over
// ranks, give results bitwise identical to one process (outcome hashes and regional fractions).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_test_util.hpp"

namespace fs = std::filesystem;

namespace {

int sh(const std::string& cmd, std::string* out = nullptr) {
  const auto r = lungdose::clitest::sh(cmd);
  if (out) *out = r.out;
  return r.status;
}

nlohmann::json summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

std::string mpirun() {
  // Oversubscribe: CI machines may have fewer cores than ranks; --bind-to none for hybrid MPI+OpenMP.
  return "mpirun --allow-run-as-root --oversubscribe --bind-to none -np 2 ";
}

bool have_mpi() {
#ifndef LUNGDOSE_HAVE_MPI
  return false;
#else
  return sh("command -v mpirun >/dev/null") == 0;
#endif
}

const std::string kSmallCase =
    " --quiet --threads 1 --set particles.count=20000 --set subject.synthetic.voxel_size_mm=3 ";

}  // namespace

TEST(Mpi, TwoRanksGiveTheSameOutcomesAsOne) {
  if (!have_mpi()) GTEST_SKIP() << "built without MPI or mpirun not found";
  const auto d = lungdose::clitest::scratch("lungdose_mpi_run");
  std::string log;
  ASSERT_EQ(sh(std::string(LUNGDOSE_BINARY) + " run" + kSmallCase + "--out " + (d / "one").string(), &log), 0) << log;
  ASSERT_EQ(sh(mpirun() + LUNGDOSE_BINARY + " run" + kSmallCase + "--out " + (d / "two").string(), &log), 0) << log;
  const auto a = summary(d / "one"), b = summary(d / "two");
  EXPECT_EQ(b["ranks"].get<int>(), 2);
  EXPECT_EQ(a["outcome_hash"], b["outcome_hash"]);
  EXPECT_EQ(a["mass_balance"]["counts"], b["mass_balance"]["counts"]);
  EXPECT_EQ(a["deposition"]["lobes"], b["deposition"]["lobes"]);
  fs::remove_all(d);
}

TEST(Mpi, StudyCasesOnTwoRanksEqualOneRank) {
  if (!have_mpi()) GTEST_SKIP() << "built without MPI or mpirun not found";
  const auto d = lungdose::clitest::scratch("lungdose_mpi_study");
  std::ofstream(d / "study.toml")
      << "[study]\nname = \"mpi\"\nset = [\"particles.count=5000\", \"subject.synthetic.voxel_size_mm=3\"]\n"
         "[aerosols.small]\nset = [\"aerosol.mmad_um=3\"]\n[aerosols.large]\nset = [\"aerosol.mmad_um=6\"]\n";
  std::string log;
  const std::string study = " study " + (d / "study.toml").string() + " --quiet --threads 1 --out ";
  ASSERT_EQ(sh(std::string(LUNGDOSE_BINARY) + study + (d / "one").string(), &log), 0) << log;
  ASSERT_EQ(sh(mpirun() + LUNGDOSE_BINARY + study + (d / "two").string(), &log), 0) << log;
  for (const char* c : {"small", "large"})
    EXPECT_EQ(summary(d / "one" / c)["outcome_hash"], summary(d / "two" / c)["outcome_hash"]) << c;
  EXPECT_TRUE(fs::exists(d / "two" / "study_summary.csv"));
  EXPECT_TRUE(fs::exists(d / "two" / "study_report.html"));
  // Rank 1's case reaches the study table through the gather of its in-memory results.
  auto table = [&](const char* run) {
    std::ifstream in(d / run / "study_summary.json");
    return nlohmann::json::parse(in)["cases"];
  };
  const auto one = table("one"), two = table("two");
  EXPECT_EQ(one.size(), 2u);
  EXPECT_EQ(one, two);
  fs::remove_all(d);
}
