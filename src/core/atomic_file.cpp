#include "core/atomic_file.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <csignal>
#include <cerrno>
#include <cstring>

#include "core/error.hpp"

namespace lungdose {

namespace fs = std::filesystem;

namespace {

// Temporary files not yet committed, for the SIGINT/SIGTERM handler: fixed slots of plain characters,
// because a signal handler may only call async-signal-safe functions (unlink) on memory it need not
// allocate. A file without a slot (all taken) is still removed by remove_stale_temp_files at the next start.
constexpr int kTempSlots = 64;
struct TempSlot {
  std::atomic<int> state{0};  // 0 free, 1 being written, 2 holds a live temporary path
  char path[4096];
};
TempSlot g_temp[kTempSlots];

void register_temp(const fs::path& p) {
  const std::string s = p.string();
  if (s.size() >= sizeof(TempSlot::path)) return;
  for (auto& slot : g_temp) {
    int expected = 0;
    if (!slot.state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(slot.path, s.c_str(), s.size() + 1);
    slot.state.store(2);
    return;
  }
}

void unregister_temp(const fs::path& p) {
  const std::string s = p.string();
  for (auto& slot : g_temp) {
    int expected = 2;
    if (slot.state.load() == 2 && std::strcmp(slot.path, s.c_str()) == 0 && slot.state.compare_exchange_strong(expected, 1))
      slot.state.store(0);
  }
}

extern "C" void remove_temp_files_and_die(int sig) {
  for (auto& slot : g_temp)
    if (slot.state.load() == 2) ::unlink(slot.path);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

void install_interrupt_cleanup() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, remove_temp_files_and_die);
}

std::size_t remove_stale_temp_files(const fs::path& dir) {
  std::error_code ec;
  std::size_t removed = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    // temp_path_for's names: ".<stem>.tmp<pid>-<counter><ext>", and "<that>.d" folders of two-file images.
    const std::string name = it->path().filename().string();
    const auto at = name.rfind(".tmp");
    if (name.size() < 2 || name[0] != '.' || at == std::string::npos || at == 0) continue;
    std::size_t i = at + 4, digits = 0;
    long pid = 0;
    while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i])) && digits < 10) pid = pid * 10 + (name[i++] - '0'), ++digits;
    if (digits == 0 || i >= name.size() || name[i] != '-' || i + 1 >= name.size() || !std::isdigit(static_cast<unsigned char>(name[i + 1])))
      continue;
    // A file of a process that still runs (this one, or another run into the same folder) is left alone.
    if (pid <= 0 || pid > 0x7fffffffL || pid == ::getpid() || ::kill(pid_t(pid), 0) == 0 || errno == EPERM) continue;
    std::error_code e2;
    if (fs::remove_all(it->path(), e2) > 0 && !e2) ++removed;
  }
  return removed;
}

void discard_temp_file(const fs::path& temp) {
  std::error_code ec;
  fs::remove(temp, ec);
  unregister_temp(temp);
}

fs::path temp_path_for(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  const auto name = path.filename().string();
  // Keep the extension last so that writers that dispatch on it (ITK) still work.
  const auto ext = path.extension().string() == ".gz" ? path.stem().extension().string() + ".gz" : path.extension().string();
  const auto stem = name.substr(0, name.size() - ext.size());
  fs::path temp = path.parent_path() / fmt::format(".{}.tmp{}-{}{}", stem, ::getpid(), counter++, ext);
  register_temp(temp);
  return temp;
}

void commit_temp_file(const fs::path& temp, const fs::path& path) {
  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec) {
    discard_temp_file(temp);
    throw InputError(fmt::format("{}: cannot write file: {}", path.string(), ec.message()));
  }
  unregister_temp(temp);
}

AtomicFile::AtomicFile(fs::path path, bool binary) : path_(std::move(path)), temp_(temp_path_for(path_)) {
  errno = 0;
  out_.open(temp_, binary ? std::ios::out | std::ios::binary | std::ios::trunc : std::ios::out | std::ios::trunc);
  if (!out_)
    throw InputError(fmt::format("{}: cannot open for writing: {}", path_.string(), errno ? std::strerror(errno) : "unknown error"));
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    discard_temp_file(temp_);
  }
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  const int err = errno;  // of the failed write, if any
  out_.close();
  if (!ok) {
    discard_temp_file(temp_);
    committed_ = true;
    throw InputError(fmt::format("{}: write failed: {}", path_.string(), err ? std::strerror(err) : "disk full?"));
  }
  commit_temp_file(temp_, path_);
  committed_ = true;
}

void write_file_atomic(const fs::path& path, std::string_view content) {
  AtomicFile f(path, true);
  f.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  f.commit();
}

void ensure_directory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError(fmt::format("{}: cannot create output directory: {}", dir.string(), ec ? ec.message() : "not a directory"));
}

}  // namespace lungdose
