// Helpers shared by the command-line tests: run the real binary (LUNGDOSE_BINARY) or a shell command and
// collect its exit status and output, make a fresh scratch folder, write a text file.
//
// Scratch folders carry the process id, so several checkouts running the suite at once on one machine
// do not share a folder under the temporary directory; the folders a process made are removed when it
// exits, unless LUNGDOSE_KEEP_SCRATCH is set (to look at a failing test's files).
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

namespace lungdose::clitest {

namespace fs = std::filesystem;

/// What a command did.
struct Result {
  int status = -1;  ///< exit status; -1 when it could not start or was killed by a signal
  std::string out;  ///< stdout and stderr together
};

/// Run `cmd` through the shell with stderr joined to stdout.
inline Result sh(const std::string& cmd) {
  Result r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), int(buf.size()), p)) r.out += buf.data();
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

/// Run the lungdose binary with `args` (a shell command line fragment).
inline Result run(const std::string& args) { return sh(std::string(LUNGDOSE_BINARY) + " " + args); }

namespace detail {
/// The scratch folders this process made; removed at exit unless LUNGDOSE_KEEP_SCRATCH is set.
struct ScratchFolders {
  std::vector<fs::path> made;
  ~ScratchFolders() {
    if (std::getenv("LUNGDOSE_KEEP_SCRATCH")) return;
    std::error_code ec;
    for (const auto& d : made) fs::remove_all(d, ec);
  }
};
inline ScratchFolders& scratch_folders() {
  static ScratchFolders f;
  return f;
}
}  // namespace detail

/// A fresh, empty folder <temp>/<prefix_and_name>_<pid> (e.g. "lungdose_cli_badkey").
inline fs::path scratch(const std::string& prefix_and_name) {
  const auto d = fs::temp_directory_path() / (prefix_and_name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  detail::scratch_folders().made.push_back(d);
  return d;
}

/// Write `text` to `p` as is (binary mode).
inline void write_text(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

inline bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

}  // namespace lungdose::clitest
