#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace fs = std::filesystem;

TEST(AtomicFile, FileAppearsOnlyOnCommit) {
  const auto dir = fs::temp_directory_path() / "lungdose_atomic_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto path = dir / "out.json";
  {
    lungdose::AtomicFile f(path);
    f.stream() << "{}";
    EXPECT_FALSE(fs::exists(path));
    f.commit();
  }
  EXPECT_TRUE(fs::exists(path));
  {
    lungdose::AtomicFile f(dir / "abandoned.json");
    f.stream() << "half";
  }  // destroyed without commit: nothing left behind
  EXPECT_FALSE(fs::exists(dir / "abandoned.json"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, TempPathKeepsCompoundExtension) {
  const auto t = lungdose::temp_path_for("/x/labels.nii.gz");
  EXPECT_EQ(t.parent_path(), fs::path("/x"));
  EXPECT_TRUE(t.filename().string().ends_with(".nii.gz"));
}

TEST(AtomicFile, UnwritableDirectoryIsInputError) {
  EXPECT_THROW(lungdose::AtomicFile("/nonexistent_dir_lungdose/x.json"), lungdose::InputError);
}

TEST(Assert, FailureNamesExpressionAndValues) {
  try {
    const int n = 3;
    LD_ASSERT(n == 4, "n = {}", n);
    FAIL();
  } catch (const lungdose::InternalError& e) {
    EXPECT_NE(std::string(e.what()).find("n == 4"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("n = 3"), std::string::npos);
  }
}

// Interrupted runs: SIGTERM (or SIGINT, SIGHUP) removes the temporary files of the run, which then
// ends by the signal as before; temporary files of processes that no longer run go at the next start.
TEST(AtomicFile, TerminationSignalRemovesUncommittedTemporaryFiles) {
  const auto dir = fs::temp_directory_path() / "lungdose_atomic_signal";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    lungdose::install_interrupt_cleanup();
    lungdose::AtomicFile f(dir / "tree.vtp");
    f.stream() << "half of a file" << std::flush;
    std::raise(SIGTERM);
    std::_Exit(3);  // not reached
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << status;
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 0) << "a temporary file survived";
  fs::remove_all(dir);
}

TEST(AtomicFile, StaleTemporaryFilesOfEndedProcessesAreRemoved) {
  const auto dir = fs::temp_directory_path() / "lungdose_atomic_stale";
  fs::remove_all(dir);
  fs::create_directories(dir / ".labels.tmp2147483646-3.mhd.d");  // a two-file image's folder
  // 2147483646 is above any pid the kernel hands out (pid_max <= 2^22): the process is gone.
  const auto stale = dir / ".tree.tmp2147483646-18.vtp";
  const auto mine = lungdose::temp_path_for(dir / "flow.csv");  // this process: still running
  const auto user = dir / "notes.tmp1-1.txt";                  // not one of ours (no leading dot)
  for (const auto& p : {stale, mine, user}) std::ofstream(p) << "x";
  EXPECT_EQ(lungdose::remove_stale_temp_files(dir), 2u);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_FALSE(fs::exists(dir / ".labels.tmp2147483646-3.mhd.d"));
  EXPECT_TRUE(fs::exists(mine));
  EXPECT_TRUE(fs::exists(user));
  lungdose::discard_temp_file(mine);
  EXPECT_FALSE(fs::exists(mine));
  fs::remove_all(dir);
}
