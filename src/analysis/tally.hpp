#pragma once
/// One bin of a deposition tally: mass and exact particle count (tallies.hpp, breaths.hpp).
#include <cstdint>

namespace lungdose::analysis {

/// Mass [kg] and number of particles of one tally bin.
struct Tally {
  double mass = 0;
  std::int64_t count = 0;
  void add(double m) {
    mass += m;
    ++count;
  }
  Tally& operator+=(const Tally& o) {
    mass += o.mass;
    count += o.count;
    return *this;
  }
};
inline Tally operator+(Tally a, const Tally& b) { return a += b; }

}  // namespace lungdose::analysis
