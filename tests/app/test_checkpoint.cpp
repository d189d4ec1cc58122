// The checkpoint format refuses every damaged file, and the solver state survives a
// checkpoint round trip exactly: a simulation continued from a decoded checkpoint
// repeats the original bit for bit.
#include <gtest/gtest.h>

#include <limits>

#include "../same_state.hpp"
#include "checkpoint.hpp"

namespace {

using app::ckpt::CheckpointError;
using app::ckpt::Records;
using namespace dem;

Records sample_records() {
  Records r("test");
  r.put("a", std::vector<double>{1.5, -2.25, 1e300, 0}, {2, 2});
  r.put("b", std::vector<int32_t>{7, -8, 9}, {3});
  r.put_scalar("c", int64_t(1) << 40);
  r.put_text("d", "text with\nnewline");
  r.put("e", std::vector<float>{}, {0});
  return r;
}

TEST(CheckpointFormat, RoundTrip) {
  const Records r = app::ckpt::decode(app::ckpt::encode(sample_records()), "mem");
  EXPECT_EQ(r.get<double>("a", 2), (std::vector<double>{1.5, -2.25, 1e300, 0}));
  EXPECT_EQ(r.get<int32_t>("b", 1), (std::vector<int32_t>{7, -8, 9}));
  EXPECT_EQ(r.scalar<int64_t>("c"), int64_t(1) << 40);
  EXPECT_EQ(r.text("d"), "text with\nnewline");
  EXPECT_TRUE(r.get<float>("e", 1).empty());
}

TEST(CheckpointFormat, EveryTruncationAndExtensionRefused) {
  const std::string b = app::ckpt::encode(sample_records());
  for (size_t len = 0; len < b.size(); ++len)
    EXPECT_THROW(app::ckpt::decode(b.substr(0, len), "mem"), CheckpointError) << "length " << len;
  EXPECT_THROW(app::ckpt::decode(b + '\0', "mem"), CheckpointError);
}

TEST(CheckpointFormat, EverySingleByteChangeRefused) {
  const std::string b = app::ckpt::encode(sample_records());
  for (size_t k = 0; k < b.size(); ++k)
    for (int bit : {1, 128}) {
      std::string c = b;
      c[k] = char(c[k] ^ bit);
      EXPECT_THROW(app::ckpt::decode(c, "mem"), CheckpointError) << "byte " << k << " bit " << bit;
    }
}

TEST(CheckpointFormat, OtherVersionRefusedByName) {
  std::string b = app::ckpt::encode(sample_records());
  b[8] = char(app::ckpt::kVersion + 1);
  try {
    app::ckpt::decode(b, "old.bin");
    FAIL() << "accepted";
  } catch (const CheckpointError& e) {
    const auto v = app::ckpt::kVersion;
    const std::string want = "old.bin: checkpoint format version " + std::to_string(v + 1) +
                             "; this build reads version " + std::to_string(v) + " only";
    EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
  }
}

TEST(CheckpointFormat, CheckedAccessNamesTheRecord) {
  const Records r = sample_records();
  auto message = [&](auto&& f) {
    try { f(); } catch (const CheckpointError& e) { return std::string(e.what()); }
    return std::string("no error");
  };
  EXPECT_EQ(message([&] { r.get<double>("zz", 1); }), "test: record 'zz' is missing");
  EXPECT_EQ(message([&] { r.get<float>("a", 2); }), "test: record 'a' holds float64, expected float32");
  EXPECT_EQ(message([&] { r.get<double>("a", 1); }), "test: record 'a' has rank 2, expected 1");
}

using test::bonded_packing;

TEST(Checkpoint, ContinuedSimulationRepeatsTheOriginalExactly) {
  Simulation a = bonded_packing();
  a.p.material.rho = real(2.5);  // not the default: the density must travel too
  app::RunFrame fa{"biaxial", a.cell.h, {}};
  Records r;
  app::put_simulation(r, a, fa);
  Simulation b;
  app::RunFrame fb;
  app::get_simulation(app::ckpt::decode(app::ckpt::encode(r), "mem"), b, fb);
  EXPECT_EQ(fb.stage, "biaxial");
  EXPECT_EQ(b.p.material.rho, real(2.5));
  a.run(400);
  b.run(400);  // crosses neighbour rebuilds and re-sorts
  EXPECT_GT(a.nl.builds, 1);
  test::expect_same_state(a, b);
}

// A well-formed file (valid checksum) with an index out of range is still refused,
// before the simulation is touched.
TEST(Checkpoint, InconsistentContentRefusedAndTargetUntouched) {
  const Simulation a = bonded_packing();
  Records good;
  app::put_simulation(good, a, app::RunFrame{});
  for (const char* name : {"nl.pair_j", "p.gid", "nl.offsets"}) {
    Records bad("bad");
    for (const auto& [k, rec] : good.map()) {
      auto copy = rec;
      if (k == name) { int32_t big = a.p.n + 5; std::memcpy(copy.data.data(), &big, 4); }
      bad.insert(k, copy);
    }
    Simulation target;
    app::RunFrame frame;
    frame.stage = "untouched";
    EXPECT_THROW(app::get_simulation(app::ckpt::decode(app::ckpt::encode(bad), "bad"), target, frame),
                 CheckpointError) << name;
    EXPECT_EQ(target.p.n, 0);
    EXPECT_EQ(frame.stage, "untouched");
  }
}

// The density must be positive and finite.
TEST(Checkpoint, BadDensityRefusedByName) {
  const Simulation a = bonded_packing();
  Records good;
  app::put_simulation(good, a, app::RunFrame{});
  using lim = std::numeric_limits<real>;
  for (const real rho : {real(0), real(-1), lim::quiet_NaN(), lim::infinity()}) {
    Records bad("bad");
    for (const auto& [k, rec] : good.map())
      if (k != "p.density") bad.insert(k, rec);
    bad.put_scalar("p.density", rho);
    Simulation target;
    app::RunFrame frame;
    try {
      app::get_simulation(app::ckpt::decode(app::ckpt::encode(bad), "bad"), target, frame);
      ADD_FAILURE() << "accepted density " << rho;
    } catch (const CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find("record 'p.density' out of range"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
