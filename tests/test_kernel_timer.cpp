// The built-in kernel timer (dem::profile, behind --profile) against the kernels a step
// launches: names that carry the model's features, one force pass of each kind a step,
// one neighbour count and scan a rebuild; a tools callback set before it keeps its events.
#include <gtest/gtest.h>

#include <map>

#include "helpers.hpp"
#include "kernel_timer.hpp"

namespace {

using namespace dem;
using namespace dem::test;

std::map<std::string, long> calls() {
  std::map<std::string, long> c;
  for (const auto& t : profile::kernel_times()) c[t.name] = t.calls;
  return c;
}

TEST(KernelTimer, CountsTheKernelsOfEachStep) {
  Simulation sim = bonded_packing();
  const int builds0 = sim.nl.builds;
  const long steps = 200;
  profile::start();
  sim.run(steps);
  profile::stop();
  const int builds = sim.nl.builds - builds0;
  ASSERT_GT(builds, 0) << "the test needs rebuilds to count";
  const auto c = calls();
  EXPECT_EQ(c.at("dem::force_pairs[friction,cohesion,rotation,damping]"), steps);
  EXPECT_EQ(c.at("dem::force_gather[friction,cohesion,rotation,damping]"), steps);
  EXPECT_EQ(c.at("dem::neighbor_count"), builds);
  EXPECT_EQ(c.at("dem::neighbor_scan"), builds);  // a parallel_scan
  for (const auto& t : profile::kernel_times()) {
    EXPECT_GE(t.seconds, 0) << t.name;
    EXPECT_TRUE(t.name.rfind("dem::", 0) == 0 || t.name.rfind("Kokkos::", 0) == 0)
        << t.name << ": a step's kernels are ours (dem::) or Kokkos's own (allocations, fills)";
  }
  // Stopped: nothing more is counted.
  sim.run(10);
  EXPECT_EQ(calls().at("dem::force_pairs[friction,cohesion,rotation,damping]"), steps);
}

TEST(KernelTimer, NamesCarryTheModel) {
  Simulation sim = bonded_packing();
  sim.model = ModelFlags::none().with_damping();
  profile::start();
  sim.run(5);
  profile::stop();
  const auto c = calls();
  EXPECT_EQ(c.at("dem::force_pairs[damping]"), 5);
  EXPECT_EQ(c.at("dem::force_gather[damping]"), 5);
  EXPECT_EQ(c.count("dem::force_pairs[friction,cohesion,rotation,damping]"), 0u);
}

// A tools library the user loaded registers callbacks; the timer passes its events on.
long user_begins = 0, user_ends = 0;
void user_begin(const char*, uint32_t, uint64_t* id) { *id = 42; ++user_begins; }
void user_end(uint64_t id) { user_ends += id == 42; }

TEST(KernelTimer, KeepsTheCallbacksOfAToolsLibrary) {
  namespace KT = Kokkos::Tools::Experimental;
  Simulation sim = bonded_packing();
  const KT::EventSet saved = KT::get_callbacks();
  KT::set_begin_parallel_for_callback(user_begin);
  KT::set_end_parallel_for_callback(user_end);
  profile::start();
  sim.run(3);
  profile::stop();
  EXPECT_EQ(user_begins, user_ends) << "every end with the id the library gave at its begin";
  EXPECT_GE(user_begins, 3 * 2) << "the two force passes of each step are parallel_fors";
  const long seen = user_begins;
  sim.run(1);  // after stop the library has its callbacks back
  EXPECT_GT(user_begins, seen);
  KT::set_callbacks(saved);
}

TEST(KernelTimer, TableAndCsvAddUp) {
  const std::vector<profile::KernelTime> t{{"dem::a", 4, 0.2}, {"dem::b", 1, 0.3}};
  const std::string csv = profile::csv(t, 1.0);
  EXPECT_NE(csv.find("\"dem::a\",4,0.2,0.05,0.2"), std::string::npos) << csv;
  const std::string table = profile::table(t, 1.0);
  EXPECT_NE(table.find("(outside kernels)"), std::string::npos);
  EXPECT_NE(table.find("50.0%"), std::string::npos) << "0.5 s of 1 s outside the kernels:\n" << table;
}

}  // namespace
