// I/O: JSON merge keeps other keys, VTK segments across the boundary. State folders
// (written by the app's writer, read by the analysis) and dem-analyze end to end on a
// constructed run folder: test_app_snapshot.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include "analyze.hpp"
#include "chains.hpp"
#include "construct.hpp"
#include "files.hpp"
#include "pairs.hpp"
#include "report.hpp"
#include "tables.hpp"
#include "vtk.hpp"

namespace analysis {
namespace {

std::string temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("dem-analysis-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

std::vector<std::string> keys_of(const Json& o) {
  std::vector<std::string> k;
  for (const auto& kv : o.items()) k.push_back(kv.key());
  return k;
}

// merge_into_json_file (how dem-analyze merges into summary.json) on a constructed file:
// the other keys keep their order and values, present keys are replaced in place, new
// ones are appended, non-finite numbers become null, no temporary file stays behind.
TEST(Json, ParseMergeDumpKeepsOtherValues) {
  const std::string text =
      "{\n    \"a\" : 0.10000000000000001,\n    \"s\" : \"x\\\"y\\\\z\\u00e9 \\ud83d\\ude00\",\n"
      "    \"n\" : null,\n    \"t\" : true,\n    \"f\" : false,\n    \"big\" : 9007199254740993,\n"
      "    \"neg\" : -7,\n    \"arr\" : [1, -2.5e-3, {\"k\" : []}],\n    \"obj\" : {\"z\" : 1, \"y\" : {}},\n"
      "    \"bands\" : \"old\",\n    \"tail\" : 1e300\n}\n";
  const Json before = Json::parse(text);
  const std::string dir = temp_dir("json");
  const std::string path = dir + "/summary.json";
  write_atomic(path, text);

  Json add = Json::object();
  add["bands"] = Json::object();
  add["bands"]["count"] = 1;
  add["bands"]["width_d"] = std::nan("");
  add["fabric"] = Json::object();
  add["fabric"]["contacts"] = 12;
  add["fabric"]["phi"] = Json::array({0.5, 0.0, 0.0, 0.5});
  add["sizes"] = Json::object();
  add["sizes"]["d_max_over_d_min"] = std::numeric_limits<double>::infinity();
  add["sizes"]["d_min"] = -std::numeric_limits<double>::infinity();
  add["analysis"] = Json::object();
  add["analysis"]["tool"] = "dem-analyze";
  merge_into_json_file(path, add);

  const std::string out = read_text(path);
  for (const char* bad : {"nan", "NaN", "inf", "Infinity"}) EXPECT_EQ(out.find(bad), std::string::npos) << bad;
  const Json k = Json::parse(out);
  ASSERT_TRUE(k.is_object());
  EXPECT_EQ(keys_of(k), (std::vector<std::string>{"a", "s", "n", "t", "f", "big", "neg", "arr", "obj", "bands", "tail",
                                                  "fabric", "sizes", "analysis"}));
  for (const auto& kv : before.items())
    if (kv.key() != "bands") EXPECT_EQ(k.at(kv.key()), kv.value()) << kv.key();
  EXPECT_EQ(k.at("a").get<double>(), 0.10000000000000001);
  EXPECT_EQ(k.at("s").get<std::string>(), "x\"y\\z\xc3\xa9 \xf0\x9f\x98\x80");
  EXPECT_TRUE(k.at("n").is_null());
  EXPECT_EQ(k.at("t"), true);
  EXPECT_EQ(k.at("f"), false);
  EXPECT_EQ(k.at("big").get<std::int64_t>(), 9007199254740993LL);  // beyond double precision, kept exact
  EXPECT_EQ(k.at("neg").get<int>(), -7);
  EXPECT_EQ(k.at("arr").size(), 3u);
  EXPECT_EQ(k.at("arr").at(1).get<double>(), -2.5e-3);
  EXPECT_TRUE(k.at("arr").at(2).at("k").is_array());
  EXPECT_EQ(k.at("arr").at(2).at("k").size(), 0u);
  EXPECT_EQ(keys_of(k.at("obj")), (std::vector<std::string>{"z", "y"}));
  EXPECT_EQ(k.at("tail").get<double>(), 1e300);
  // The new objects, with NaN and infinities as null.
  ASSERT_TRUE(k.at("bands").is_object());
  EXPECT_EQ(k.at("bands").at("count").get<int>(), 1);
  EXPECT_TRUE(k.at("bands").at("width_d").is_null());
  EXPECT_EQ(k.at("fabric").at("contacts").get<int>(), 12);
  EXPECT_EQ(k.at("fabric").at("phi").at(3).get<double>(), 0.5);
  EXPECT_TRUE(k.at("sizes").at("d_max_over_d_min").is_null());
  EXPECT_TRUE(k.at("sizes").at("d_min").is_null());
  EXPECT_EQ(k.at("analysis").at("tool").get<std::string>(), "dem-analyze");
  EXPECT_EQ(keys_of(k.at("bands")), (std::vector<std::string>{"count", "width_d"}));
  // Written through a temporary name: only summary.json is left in the folder.
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"summary.json"}));
  // Merging again (dem-analyze run twice) changes nothing.
  merge_into_json_file(path, add);
  EXPECT_EQ(read_text(path), out);

  // No file yet: an object with just the new keys.
  const std::string fresh = dir + "/fresh.json";
  merge_into_json_file(fresh, add);
  EXPECT_EQ(keys_of(Json::parse(read_text(fresh))), (std::vector<std::string>{"bands", "fabric", "sizes", "analysis"}));
  // Not an object, or not JSON: an error, and the file is left as it was.
  for (const std::string bad : {"[1, 2]\n", "{\"a\": 1,}\n", "[1 2]\n", "{\"a\": NaN}\n"}) {
    write_atomic(path, bad);
    EXPECT_THROW(merge_into_json_file(path, add), std::runtime_error) << bad;
    EXPECT_EQ(read_text(path), bad);
  }
  std::filesystem::remove_all(dir);
}

std::string base64_decode(const std::string& s) {
  std::string out;
  unsigned v = 0;
  int bits = 0;
  for (char c : s) {
    int d = c >= 'A' && c <= 'Z' ? c - 'A' : c >= 'a' && c <= 'z' ? c - 'a' + 26 : c >= '0' && c <= '9' ? c - '0' + 52
          : c == '+' ? 62 : c == '/' ? 63 : -1;
    if (d < 0) continue;  // whitespace and padding
    v = (v << 6) | unsigned(d);
    bits += 6;
    if (bits >= 8) { bits -= 8; out += char((v >> bits) & 0xFF); }
  }
  return out;
}

TEST(Vtk, ContactAcrossTheBoundaryIsDrawnOnBothSides) {
  Mat2 h;
  h << 10, 0, 0, 8;
  Snapshot sn;
  sn.h = sn.h_ref = h;
  for (auto x : {Vec2(0.2, 4), Vec2(9.5, 4.1), Vec2(5, 5), Vec2(5.9, 5)}) {
    Particle p;
    p.gid = sn.n();
    p.x = x;
    p.s = h.inverse() * x;
    sn.p.push_back(p);
  }
  Contact across, inside;
  across.i = 0; across.j = 1; across.xi = sn.p[0].x; across.l = Vec2(-0.7, 0.1);
  inside.i = 2; inside.j = 3; inside.xi = sn.p[2].x; inside.l = Vec2(0.9, 0);
  sn.c = {across, inside};
  const auto seg = contact_segments(sn);
  ASSERT_EQ(seg.size(), 3u);
  EXPECT_NEAR((seg[0].b - Vec2(-0.5, 4.1)).norm(), 0, 1e-12);  // i to the image of j
  EXPECT_TRUE(seg[1].copy);
  EXPECT_NEAR((seg[1].a - Vec2(10.2, 4.0)).norm(), 0, 1e-12);  // image of i to j
  EXPECT_NEAR((seg[1].b - sn.p[1].x).norm(), 0, 1e-12);
  EXPECT_FALSE(seg[2].copy);
  const std::string v = vtp_segments(seg, {VtkArray::scalar("f_el", {1, 1, 2})});
  EXPECT_NE(v.find("NumberOfPoints=\"6\""), std::string::npos);
  EXPECT_NE(v.find("NumberOfLines=\"3\""), std::string::npos);
  // Inline binary arrays: decode the radius array back (NaN included).
  const std::string pv = vtp_points({Vec2(1, 2), Vec2(3, 4)}, {VtkArray::scalar("radius", {0.5, std::nan("")})});
  const size_t at = pv.find("Name=\"radius\"");
  ASSERT_NE(at, std::string::npos);
  const size_t b0 = pv.find('>', at) + 1, b1 = pv.find('<', b0);
  const std::string raw = base64_decode(pv.substr(b0, b1 - b0));
  ASSERT_EQ(raw.size(), 4u + 16u);
  uint32_t nbytes;
  double vals[2];
  std::memcpy(&nbytes, raw.data(), 4);
  std::memcpy(vals, raw.data() + 4, 16);
  EXPECT_EQ(nbytes, 16u);
  EXPECT_EQ(vals[0], 0.5);
  EXPECT_TRUE(std::isnan(vals[1]));
  const std::string p = pvd({{0.01, 1, "a.vtp", "contacts"}});
  EXPECT_NE(p.find("part=\"1\""), std::string::npos);
  EXPECT_NE(CsvTable().add("x", {std::nan(""), 2}).str().find("nan\n2\n"), std::string::npos);
}

}  // namespace
}  // namespace analysis
