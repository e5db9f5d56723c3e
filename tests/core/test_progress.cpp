// Progress sinks: what the Python module's progress callback receives.
#include <gtest/gtest.h>

#include <mutex>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <vector>

#include "core/progress.hpp"

namespace lungdose {

namespace {
struct Recorder {
  std::mutex m;
  std::vector<std::tuple<std::string, std::uint64_t, std::uint64_t>> calls;
  Progress::Sink sink() {
    return [this](const std::string& label, std::uint64_t done, std::uint64_t total) {
      const std::lock_guard lock(m);
      calls.emplace_back(label, done, total);
    };
  }
};
}  // namespace

TEST(ProgressSink, ReportsStartThrottledAdvancesAndCompletion) {
  Recorder rec;
  Progress::set_thread_sink(rec.sink(), 0.0);  // no throttling: every advance reports
  {
    Progress p("work", 10);
    for (int i = 0; i < 3; ++i) p.advance(2);  // strides, remainder never advanced
    p.finish();
  }
  Progress::set_thread_sink({});
  ASSERT_GE(rec.calls.size(), 3u);
  EXPECT_EQ(rec.calls.front(), std::make_tuple(std::string("work"), 0ull, 10ull));
  EXPECT_EQ(rec.calls.back(), std::make_tuple(std::string("work"), 10ull, 10ull));  // finish() = complete
  for (const auto& [label, done, total] : rec.calls) EXPECT_LE(done, total);
}

TEST(ProgressSink, DestroyedWithoutFinishReportsTheCountReached) {
  Recorder rec;
  Progress::set_thread_sink(rec.sink(), 1000.0);
  try {
    Progress p("work", 10);
    p.advance(4);
    throw std::runtime_error("stopped");
  } catch (const std::runtime_error&) {
  }
  Progress::set_thread_sink({});
  ASSERT_EQ(rec.calls.size(), 2u);  // start, then the count at destruction (advance was throttled)
  EXPECT_EQ(std::get<1>(rec.calls.back()), 4u);
}

TEST(ProgressSink, BelongsToTheThreadThatSetIt) {
  Recorder rec;
  Progress::set_thread_sink(rec.sink(), 0.0);
  std::thread other([] {
    Progress p("elsewhere", 1);
    p.advance();
  });
  other.join();
  { Progress p("here", 1); }
  Progress::set_thread_sink({});
  for (const auto& c : rec.calls) EXPECT_EQ(std::get<0>(c), "here");
  EXPECT_FALSE(rec.calls.empty());
}

}  // namespace lungdose
