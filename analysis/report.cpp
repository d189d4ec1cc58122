#include "report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "files.hpp"
#include "tables.hpp"

namespace analysis {

namespace {

Json vec2(const Vec2& v) {
  Json a = Json::array();
  a.push_back(v.x());
  a.push_back(v.y());
  return a;
}

// A line's angle to the horizontal (axis 2) and to the vertical (axis 1, the loading
// axis), both in [0, 90], from its angle in [0, 180) to the horizontal.
double to_horizontal(double deg) { return std::min(deg, 180 - deg); }
double to_vertical(double deg) { return std::abs(90 - deg); }

Json pq_json(const Direction& d) {
  Json pq = Json::array();
  pq.push_back(d.p);
  pq.push_back(d.q);
  return pq;
}

Json family_json(const Family& f, double mean_d) {
  Json o = Json::object();
  o["direction"] = pq_json(f.dir());
  o["angle_deg"] = f.measured_angle_deg;
  o["angle_to_horizontal_deg"] = to_horizontal(f.measured_angle_deg);
  o["angle_to_vertical_deg"] = to_vertical(f.measured_angle_deg);
  o["admissible_angle_deg"] = f.dir().angle_deg;
  o["period_d"] = f.dir().period / mean_d;
  o["normal"] = vec2(f.dir().normal);
  o["contrast"] = f.profile.contrast;
  o["count"] = int(f.bands.size());
  double w = 0;
  Json bands = Json::array();
  for (const auto& b : f.bands) {
    Json bo = Json::object();
    bo["center_w"] = b.center_w;
    bo["left_w"] = b.left_w;
    bo["right_w"] = b.right_w;
    bo["width_d"] = b.width / mean_d;
    bo["height"] = b.height;
    bands.push_back(bo);
    w += b.width;
  }
  o["width_d"] = f.bands.empty() ? std::numeric_limits<double>::quiet_NaN() : w / f.bands.size() / mean_d;
  o["area_fraction"] = f.area_fraction();
  o["bands"] = bands;
  return o;
}

}  // namespace

Json bands_json(const BandResult& r, double mean_d, const CrackStats& cr, bool from_bonds) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Json o = Json::object();
  const Family* f = r.families.empty() ? nullptr : &r.families.front();
  o["count"] = f ? int(f->bands.size()) : 0;
  int total = 0;
  for (const auto& fam : r.families) total += int(fam.bands.size());
  o["count_total"] = total;
  o["families_found"] = int(r.families.size());
  o["angle_deg"] = f ? f->measured_angle_deg : nan;
  o["angle_to_horizontal_deg"] = f ? to_horizontal(f->measured_angle_deg) : nan;
  o["angle_to_vertical_deg"] = f ? to_vertical(f->measured_angle_deg) : nan;
  o["admissible_angle_deg"] = f ? f->dir().angle_deg : nan;
  if (f) o["direction"] = pq_json(f->dir());
  double w = 0;
  if (f) for (const auto& b : f->bands) w += b.width;
  o["width_d"] = f ? w / f->bands.size() / mean_d : nan;
  o["period_d"] = f ? f->dir().period / mean_d : nan;
  o["contrast"] = f ? f->profile.contrast : nan;
  o["scan_best_angle_deg"] = r.scan.best();
  o["area_fraction"] = r.area_fraction();
  o["broken_source"] = from_bonds ? "bonds of the iso state" : "non-cohesive contacts";
  o["broken_total"] = cr.broken;
  o["broken_inside"] = cr.broken_inside;
  o["broken_fraction_inside"] = cr.broken_fraction_inside();
  o["broken_enrichment"] = cr.enrichment();
  o["broken_share_inside"] = cr.broken_share_inside();
  o["broken_share_outside"] = cr.broken_share_outside();
  Json fams = Json::array();
  for (const auto& fam : r.families) fams.push_back(family_json(fam, mean_d));
  o["families"] = fams;
  // Every admissible direction's periodic contrast, by name: the band's direction is the
  // largest; the others (the cell diagonal (1, 1) among them) say how clear the choice was.
  Json contrast = Json::object();
  Json dirs = Json::array();
  for (const auto& c : r.candidates) {
    contrast["p" + std::to_string(c.dir.p) + "_q" + std::to_string(c.dir.q)] = c.contrast;
    Json d = Json::object();
    d["direction"] = pq_json(c.dir);
    d["angle_deg"] = c.dir.angle_deg;
    d["period_d"] = c.dir.period / mean_d;
    d["contrast"] = c.contrast;
    dirs.push_back(d);
  }
  o["direction_contrast"] = contrast;
  o["directions"] = dirs;
  return o;
}

Json fabric_json(const Fabric& f) {
  Json o = Json::object();
  o["contacts"] = f.contacts;
  Json phi = Json::array();
  phi.push_back(f.phi(0, 0)); phi.push_back(f.phi(0, 1)); phi.push_back(f.phi(1, 0)); phi.push_back(f.phi(1, 1));
  o["phi"] = phi;
  o["anisotropy"] = f.anisotropy;
  o["major_angle_deg"] = f.major_angle_deg;
  return o;
}

Json sizes_json(const SizeStats& s) {
  Json o = Json::object();
  o["d_min"] = s.d_min;
  o["d_max"] = s.d_max;
  o["d_mean"] = s.d_mean;
  o["d_std"] = s.d_std;
  o["d_max_over_d_min"] = s.d_min > 0 ? s.d_max / s.d_min : std::numeric_limits<double>::quiet_NaN();
  return o;
}

std::string dump_json(const Json& j) { return j.dump(2) + "\n"; }

void merge_into_json_file(const std::string& path, const Json& additions) {
  if (!additions.is_object()) throw std::invalid_argument("merge_into_json_file: additions must be an object");
  Json doc = Json::object();
  if (std::filesystem::exists(path)) {
    try {
      doc = Json::parse(read_text(path));
    } catch (const Json::exception& e) {
      throw std::runtime_error(path + ": " + e.what());
    }
    if (!doc.is_object()) throw std::runtime_error(path + ": not a JSON object");
  }
  for (const auto& kv : additions.items()) doc[kv.key()] = kv.value();
  write_atomic(path, dump_json(doc));
}

std::string profile_csv(const BandResult& r, const std::vector<Vec2>& broken_where, const std::vector<Vec2>& bond_where) {
  std::vector<double> fam, w, phi, cnt, mean, smooth, in, nb, nbroken;
  for (size_t k = 0; k < r.families.size(); ++k) {
    const Family& f = r.families[k];
    const Profile& pr = f.profile;
    const size_t n = pr.smooth.size();
    std::vector<double> bb(n, 0), bo(n, 0);
    auto bin_of = [&](const Vec2& s) { return std::min(n - 1, size_t(f.dir().phi(s) * double(n))); };
    for (const auto& s : broken_where) bb[bin_of(s)] += 1;
    for (const auto& s : bond_where) bo[bin_of(s)] += 1;
    for (size_t b = 0; b < n; ++b) {
      fam.push_back(double(k));
      w.push_back(pr.w(b));
      phi.push_back(pr.w(b) / f.dir().period);
      cnt.push_back(pr.count[b]);
      mean.push_back(pr.mean[b]);
      smooth.push_back(pr.smooth[b]);
      bool inside = false;
      for (const auto& band : f.bands) inside = inside || band.contains(pr.w(b), f.dir().period);
      in.push_back(inside);
      nb.push_back(bo[b]);
      nbroken.push_back(bb[b]);
    }
  }
  CsvTable t("band profiles along the normal of each family (w real distance, phi = w / period); "
             "mean and smooth of the band field; bonds and broken bonds per bin");
  t.add("family", fam, true).add("w", w).add("phi", phi).add("count", cnt, true).add("mean", mean)
      .add("smooth", smooth).add("in_band", in, true).add("bonds", nb, true).add("broken", nbroken, true);
  return t.str();
}

std::string scan_csv(const BandResult& r) {
  CsvTable t("orientation scan: mean windowed contrast of the band field against the band angle to the horizontal");
  t.add("angle_deg", r.scan.angle_deg).add("contrast", r.scan.contrast);
  return t.str();
}

std::string candidates_csv(const BandResult& r) {
  std::vector<double> p, q, a, per, c;
  for (const auto& pr : r.candidates) {
    p.push_back(pr.dir.p); q.push_back(pr.dir.q); a.push_back(pr.dir.angle_deg);
    per.push_back(pr.dir.period); c.push_back(pr.contrast);
  }
  CsvTable t("admissible band directions h (p, q): angle to the horizontal, period (real), periodic contrast");
  t.add("p", p, true).add("q", q, true).add("angle_deg", a).add("period", per).add("contrast", c);
  return t.str();
}

}  // namespace analysis
