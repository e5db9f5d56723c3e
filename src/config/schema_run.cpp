// Case file section [run]: identity and random seed of a case.
#include "config/schema.hpp"

namespace lungdose::config {

void add_run_keys(Schema& s) {
  s.keys.push_back(string_key("run.name", "default", "Case name, used in reports and output folder names",
                              [](CaseConfig& c) -> std::string& { return c.run.name; }));
  s.keys.push_back(int_key("run.seed", 0, std::int64_t(1) << 62, 20240611,
                           "Master seed of every random stream; the same seed gives identical results on any thread or rank count",
                           [](CaseConfig& c, std::int64_t v) { c.run.seed = std::uint64_t(v); }));
  s.keys.push_back(real_key("run.max_memory_GB", "GB", 1e9, 0, 1e6, 0,
                            "Memory a run may use; a case whose estimated memory (voxel grid, stored flow, particles) exceeds it is "
                            "refused before it is allocated. 0: 80 % of the physical memory (or of the cgroup limit)",
                            [](CaseConfig& c) -> double& { return c.run.max_memory; }));
}

}  // namespace lungdose::config
