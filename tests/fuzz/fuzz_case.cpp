// A mutation fuzzer over the case parser (config::load_case_text): inputs from tests/fuzz/corpus/ are
// mutated (bit flips, byte edits, deletions, duplications, dictionary tokens of TOML and of the schema's
// keys, extreme numbers, splices of two inputs) and parsed as a case file, or their first line as a
// `--set KEY=VALUE` override. Every input must parse or end in an InputError; any other exception, an
// assertion (InternalError) or a crash is a bug: the input is written to the crash folder and the run
// fails. Deterministic for a given --seed. Built with the sanitizers by `scripts/test --sanitize`.
//
// Usage: fuzz_case CORPUS_DIR [--iterations N] [--seconds S] [--seed K] [--crashes DIR]
// (defaults: 20000 iterations, or until S seconds are up when only --seconds is given; seed 1; crash
// files in the working directory).
//
// fuzz_one() takes raw bytes, as libFuzzer's LLVMFuzzerTestOneInput does, so that a libFuzzer driver
// could reuse it; only this plain loop is built and tested.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "config/load.hpp"
#include "config/schema.hpp"
#include "core/error.hpp"

namespace fs = std::filesystem;

namespace {

// The input being parsed, for the crash handler (which may only call async-signal-safe functions).
std::vector<char> g_current;
char g_crash_path[4096] = "fuzz-crash.toml";

extern "C" void save_input_and_die(int sig) {
  const int fd = ::open(g_crash_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    if (!g_current.empty()) [[maybe_unused]] auto n = ::write(fd, g_current.data(), g_current.size());
    ::close(fd);
  }
  const char msg[] = "fuzz_case: crashed; the input is in the crash file\n";
  [[maybe_unused]] auto n = ::write(2, msg, sizeof msg - 1);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

enum class Outcome { Accepted, InputError };

/// Parse one input; returns how it ended, throws anything else (a bug).
Outcome fuzz_one(const std::uint8_t* data, std::size_t size, bool as_override) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    if (as_override) lungdose::config::load_case_text("", "fuzz.toml", {text.substr(0, text.find('\n'))});
    else lungdose::config::load_case_text(text, "fuzz.toml");
    return Outcome::Accepted;
  } catch (const lungdose::InputError&) {
    return Outcome::InputError;
  }
}

std::vector<std::string> dictionary() {
  std::vector<std::string> d = {"[", "]", "[[", "]]", "{", "}", "=", " = ", ",", ".", "\"", "'", "\"\"\"", "'''", "#", "\n", "\r\n",
                                "\\", "\\u0000", "\\U0010FFFF", "true", "false", "inf", "-inf", "nan", "+nan", "-0", "0.0", "1e308",
                                "-1e308", "4e-324", "1e-300", "9223372036854775807", "-9223372036854775808", "9223372036854775808",
                                "4611686018427387905", "0x7fffffffffffffff", "0b1", "0o7", "1_000", "1979-05-27T07:32:00Z",
                                "07:32:00", "\xff\xfe", "\xc3\xa9", "a.b.c.d.e.f.g.h"};
  for (const auto& k : lungdose::config::case_schema().keys) {
    d.push_back(k.name);
    d.push_back(k.name.substr(k.name.rfind('.') + 1));
    std::string table(1, '[');  // appended, not "[" + ...: GCC 12 warns (-Wrestrict) on that spelling
    table.append(k.name, 0, k.name.rfind('.'));
    table += "]\n";
    d.push_back(std::move(table));
  }
  return d;
}

struct Mutator {
  std::mt19937_64 rng;
  const std::vector<std::string>& dict;
  const std::vector<std::string>& corpus;
  std::size_t pick(std::size_t n) { return n ? std::size_t(rng() % n) : 0; }

  void mutate(std::string& s) {
    const int edits = 1 + int(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = pick(s.size() + 1);
      switch (rng() % 8) {
        case 0:  // flip a bit
          if (!s.empty()) s[pick(s.size())] ^= char(1u << (rng() % 8));
          break;
        case 1:  // a random byte
          if (!s.empty()) s[pick(s.size())] = char(rng());
          break;
        case 2:  // insert random bytes
          s.insert(at, 1 + pick(4), char(rng()));
          break;
        case 3: {  // delete a range
          if (s.empty()) break;
          const std::size_t b = pick(s.size());
          s.erase(b, 1 + pick(std::min<std::size_t>(64, s.size() - b)));
          break;
        }
        case 4: {  // duplicate a range (repetition deepens nesting)
          if (s.empty()) break;
          const std::size_t b = pick(s.size()), n = 1 + pick(std::min<std::size_t>(32, s.size() - b));
          const std::string piece = s.substr(b, n);
          for (std::size_t k = 0, times = 1 + pick(8); k < times; ++k) s.insert(at, piece);
          break;
        }
        case 5:
        case 6:  // a dictionary token
          s.insert(at, dict[pick(dict.size())]);
          break;
        case 7: {  // splice the tail of another corpus input
          const auto& o = corpus[pick(corpus.size())];
          if (!o.empty()) s = s.substr(0, at) + o.substr(pick(o.size()));
          break;
        }
      }
    }
    if (s.size() > 65536) s.resize(65536);
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: fuzz_case CORPUS_DIR [--iterations N] [--seconds S] [--seed K] [--crashes DIR]\n");
    return 2;
  }
  long long iterations = 20000;
  bool iterations_given = false;
  double seconds = 0;
  std::uint64_t seed = 1;
  fs::path crashes = ".";
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--iterations") iterations = std::stoll(v), iterations_given = true;
    else if (a == "--seconds") seconds = std::stod(v);
    else if (a == "--seed") seed = std::stoull(v);
    else if (a == "--crashes") crashes = v;
    else {
      std::fprintf(stderr, "fuzz_case: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  std::vector<std::string> corpus;
  for (const auto& e : fs::directory_iterator(argv[1])) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    corpus.push_back(ss.str());
  }
  if (seconds > 0 && !iterations_given) iterations = -1;  // until the time is up
  if (corpus.empty()) {
    std::fprintf(stderr, "fuzz_case: no inputs in %s\n", argv[1]);
    return 2;
  }
  std::sort(corpus.begin(), corpus.end());  // directory order is not deterministic
  fs::create_directories(crashes);
  std::snprintf(g_crash_path, sizeof g_crash_path, "%s", (crashes / "fuzz-crash.toml").c_str());
  for (int sig : {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL}) std::signal(sig, save_input_and_die);

  const auto dict = dictionary();
  Mutator m{std::mt19937_64(seed), dict, corpus};
  const auto start = std::chrono::steady_clock::now();
  long long n = 0, accepted = 0, rejected = 0, bugs = 0;
  for (;; ++n) {
    if (iterations >= 0 && n >= iterations) break;
    if (seconds > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= seconds) break;
    std::string input = corpus[std::size_t(n) % corpus.size()];
    if (n >= static_cast<long long>(corpus.size())) m.mutate(input);  // the corpus itself first, as it is
    g_current.assign(input.begin(), input.end());
    const bool as_override = n % 8 == 7;
    try {
      (fuzz_one(reinterpret_cast<const std::uint8_t*>(input.data()), input.size(), as_override) == Outcome::Accepted ? accepted
                                                                                                                       : rejected)++;
    } catch (const std::exception& e) {
      const auto path = crashes / ("fuzz-bug-" + std::to_string(n) + ".toml");
      std::ofstream(path, std::ios::binary) << input;
      std::fprintf(stderr, "fuzz_case: input %lld%s ended in %s (not an InputError); written to %s\n", n,
                   as_override ? " (as --set)" : "", e.what(), path.c_str());
      ++bugs;
    }
  }
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("fuzz_case: %lld inputs in %.1f s (%.0f/s), seed %llu: %lld accepted, %lld input errors, %lld bugs\n", n, t,
              t > 0 ? double(n) / t : 0.0, (unsigned long long)seed, accepted, rejected, bugs);
  return bugs ? 1 : 0;
}
