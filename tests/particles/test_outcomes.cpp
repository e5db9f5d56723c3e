// The particle record (OutcomeRecord, InhaledRecord): one list of arrays that the MPI gather, the
// outcome hash and the byte counts use.
#include <gtest/gtest.h>

#include <cstdint>
#include <set>

#include "aerosol/aerosol.hpp"
#include "particles/outcomes.hpp"

namespace lungdose::particles {
namespace {

TEST(OutcomeRecord, VisitsEveryArrayOnceAndCountsItsBytes) {
  Outcomes o;
  const std::size_t n = 7;
  OutcomeRecord::for_each(o, [n](auto& v) { v.resize(n); });
  EXPECT_EQ(o.size(), n);
  std::set<const void*> seen;
  std::size_t bytes = 0;
  OutcomeRecord::for_each(std::as_const(o), [&](const auto& v) {
    EXPECT_EQ(v.size(), n);
    seen.insert(&v);
    bytes += v.size() * sizeof(v[0]);
  });
  EXPECT_EQ(seen.size(), OutcomeRecord::field_count);
  EXPECT_EQ(bytes, n * OutcomeRecord::item_bytes);
  // Every array of the struct is in the record (the static_assert in outcomes.hpp guards new ones).
  for (const void* a : {static_cast<const void*>(&o.fate), static_cast<const void*>(&o.diameter),
                        static_cast<const void*>(&o.mass), static_cast<const void*>(&o.seed_time),
                        static_cast<const void*>(&o.end_time), static_cast<const void*>(&o.airway),
                        static_cast<const void*>(&o.generation), static_cast<const void*>(&o.cluster),
                        static_cast<const void*>(&o.voxel), static_cast<const void*>(&o.position)})
    EXPECT_EQ(seen.count(a), 1u);
}

TEST(InhaledRecord, PairsTheSameArraysOfTwoSets) {
  aerosol::InhaledParticles a, b;
  aerosol::InhaledRecord::for_each(a, [](auto& v) { v.resize(3); });
  a.mass = {1, 2, 3};
  aerosol::InhaledRecord::for_each_pair(b, a, [](auto& w, const auto& v) { w.assign(v.begin() + 1, v.end()); });
  EXPECT_EQ(b.size(), 2u);
  EXPECT_EQ(b.mass, (std::vector<double>{2, 3}));
  EXPECT_EQ(b.mouth_throat.size(), 2u);
  EXPECT_EQ(aerosol::InhaledRecord::item_bytes, 4 * sizeof(double) + sizeof(std::uint8_t));
}

}  // namespace
}  // namespace lungdose::particles
