#pragma once
/// Atomic file output: write to a temporary name in the same directory, then rename, so that no
/// reader ever sees a half-written file and a failed run leaves no partial output.
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace lungdose {

/// An output file stream that becomes visible under its final name only on commit().
/// Destroyed without commit() (e.g. by an exception), it removes the temporary file.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path, bool binary = false);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ofstream& stream() { return out_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  /// Flush, close and rename onto the final path. Throws InputError on I/O failure.
  void commit();

 private:
  std::filesystem::path path_, temp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Write a whole file atomically.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// A temporary path next to `path` for writers that need a file name (e.g. ITK); rename with
/// commit_temp_file. Same directory so that rename is atomic. Named ".<stem>.tmp<pid>-<n><ext>", and
/// removed by the interrupt handler until committed or discarded.
std::filesystem::path temp_path_for(const std::filesystem::path& path);
void commit_temp_file(const std::filesystem::path& temp, const std::filesystem::path& path);

/// Remove a temporary file that will not be committed (no error if it is gone).
void discard_temp_file(const std::filesystem::path& temp);

/// Interrupted runs: on SIGINT, SIGTERM or SIGHUP, remove every temporary file of this process not yet
/// committed, then end by the signal as before. Installed by the command line (main).
void install_interrupt_cleanup();
/// Remove the temporary files (and two-file image folders) that temp_path_for names, left in `dir` by
/// processes that no longer run (killed with SIGKILL, power loss). Returns how many were removed.
std::size_t remove_stale_temp_files(const std::filesystem::path& dir);

/// Create the output directory (and parents); InputError naming it when impossible.
void ensure_directory(const std::filesystem::path& dir);

}  // namespace lungdose
