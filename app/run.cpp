#include "run.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <sstream>

#include <fmt/format.h>

#include "block_reduce.hpp"
#include "checkpoint.hpp"
#include "files.hpp"
#include "measures.hpp"
#include "signals.hpp"
#include "simulation.hpp"
#include "stability.hpp"
#include "state.hpp"
#include "summary.hpp"

namespace app {

using dem::Control;
using dem::Mat2;
using dem::real;
using Clock = std::chrono::steady_clock;

namespace {

struct Row {
  std::string stage;
  long step;
  double time, eps11, eps22, epsv, s11, s22, s12, q, e, z, z_nr;
  int contacts, cohesive;
  long broken;
  double ke;
};

const char* kHeader =
    "# strains: engineering, from the strain reference (start of biaxial loading; initial cell before), "
    "compression positive; stresses in units of sigma0, compression positive; time in t* = <d> sqrt(rho / sigma0); "
    "ke in sigma0 <d>^2\n"
    "stage,step,time,eps11,eps22,epsv,s11,s22,s12,q_over_s0,e,z,z_no_rattlers,n_contacts,n_cohesive,n_broken,ke\n";

// Row <-> the numbers a checkpoint keeps of it.
constexpr size_t kRowValues = 16;
std::vector<double> row_values(const Row& r) {
  return {double(r.step), r.time, r.eps11, r.eps22, r.epsv, r.s11, r.s22, r.s12, r.q, r.e, r.z, r.z_nr,
          double(r.contacts), double(r.cohesive), double(r.broken), r.ke};
}
Row row_from(const std::string& stage, const double* v) {
  return {stage, long(v[0]), v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11],
          int(v[12]), int(v[13]), long(v[14]), v[15]};
}

// The protocol's stages in order; a checkpoint names the one it was taken in.
enum class Stage : int32_t { Shake, Compress, Settle, Load, Done };
const char* stage_name(Stage s) {
  switch (s) {
    case Stage::Shake: return "shake";
    case Stage::Compress: return "compress";
    case Stage::Settle: return "settle";
    case Stage::Load: return "biaxial";
    case Stage::Done: return "done";
  }
  return "?";
}

class Runner {
 public:
  Runner(const Scene& sc, const RunOptions& opt)
      : sc_(sc), opt_(opt), start_(Clock::now()), last_progress_(start_) {
    tty_ = isatty(STDERR_FILENO);
  }

  int run() {
    // Everything that can fail on bad input happens before the output folder is touched.
    if (opt_.resume) {
      restore(*opt_.resume);
    } else {
      if (!sc_.from_state.empty()) {
        read_state(sc_.from_state, sim_, frame_);
        check_state_units();
      } else {
        generate();
      }
      configure_numerics();
    }
    ensure_writable_dir(opt_.outdir);
    ensure_writable_dir(opt_.outdir + "/state");
    if (!opt_.resume) frame_.h_ref = frame_.s0.empty() ? sim_.cell.h : frame_.h_ref;
    last_checkpoint_ = Clock::now();
    if (sc_.from_state.empty() && sc_.shake) shake();
    if (sc_.from_state.empty() && sc_.compress) compress();
    if (sc_.biaxial) {
      settle_for_loading();
      load();
    }
    stage_id_ = Stage::Done;
    stage_ready_ = false;
    checkpoint();
    finish();
    return 0;
  }

 private:
  // --- setup -----------------------------------------------------------------
  void generate() {
    const int n = sc_.n;
    const double rmin = 1.0 / (1.0 + sc_.r_ratio), rmax = sc_.r_ratio / (1.0 + sc_.r_ratio);
    const int nx = int(std::ceil(std::sqrt(double(n)))), ny = (n + nx - 1) / nx;
    std::mt19937_64 rng(uint64_t(sc_.seed));
    std::uniform_real_distribution<double> U(0, 1);
    std::vector<double> r(static_cast<size_t>(n));
    double dsum = 0;
    for (auto& x : r) { x = rmin + (rmax - rmin) * U(rng); dsum += 2 * x; }
    const double scale = n / dsum * sc_.mean_diameter;  // sample mean diameter <d>
    for (auto& x : r) x *= scale;
    const double pitch = sc_.grid_spacing * 2 * rmax * scale;
    sim_.p = dem::Particles(n);
    sim_.p.material.rho = real(sc_.density);
    auto s = Kokkos::create_mirror_view(sim_.p.s);
    auto rad = Kokkos::create_mirror_view(sim_.p.radius);
    for (int i = 0; i < n; ++i) {
      s(i, 0) = real((i % nx + 0.5) / nx);
      s(i, 1) = real((i / nx + 0.5) / ny);
      rad(i) = real(r[size_t(i)]);
    }
    Kokkos::deep_copy(sim_.p.s, s);
    Kokkos::deep_copy(sim_.p.radius, rad);
    sim_.cell.h = {real(nx * pitch), 0, 0, real(ny * pitch)};
    // The compressed cell must stay wider than two neighbour cutoffs.
    double as = 0;
    for (double x : r) as += M_PI * x * x;
    const double side = std::sqrt(as / 0.9) * std::min(nx, ny) / std::max(nx, ny);
    if (side < 2 * (2 * rmax * scale + sc_.skin * sc_.mean_diameter))
      throw SceneError(sc_.file + ": [sample] n: " + std::to_string(n) +
                       " particles make a cell smaller than two particle diameters plus skin once compressed");
  }

  // A state's disks must be in the scene's units: its density and mean diameter are the
  // scene's [sample] density and mean_diameter (the units of every other scene value).
  void check_state_units() const {
    auto rad = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim_.p.radius);
    double dsum = 0;
    for (int i = 0; i < sim_.p.n; ++i) dsum += 2 * double(rad(i));
    const double d = dsum / sim_.p.n, rho = double(sim_.p.material.rho);
    const auto refuse = [&](const char* key, const char* what, double scene, double state) {
      const int at = sc_.line_of(std::string("sample.") + key);
      throw SceneError(fmt::format("{}{}: [sample] {}: the scene's {} {} differs from the state's {} ({}); set it to "
                                   "the state's", sc_.file, at ? ":" + std::to_string(at) : "", key, what, scene,
                                   state, sc_.from_state));
    };
    if (std::abs(rho / sc_.density - 1) > 1e-6) refuse("density", "density", sc_.density, rho);
    if (std::abs(d / sc_.mean_diameter - 1) > 1e-6) refuse("mean_diameter", "mean diameter", sc_.mean_diameter, d);
  }

  void configure_numerics() {
    sim_.contact.kn = real(sc_.kappa * sc_.sigma0);
    sim_.contact.kt = real(sim_.contact.kn / sc_.kn_over_kt);
    sim_.scheme = sc_.integrator == "verlet" ? dem::Integrator::Verlet : dem::Integrator::Gear;
    sim_.nl.skin = real(sc_.skin * sc_.mean_diameter);
    sim_.sort_every = sc_.sort_every;
    sim_.dt = real(sc_.dt_fraction) * sim_.contact_time();
    check_time_step();
    total_mass_ = total_mass(sim_.p);
    solid_area_ = solid_area(sim_.p);
  }

  // The time step against the linear stability limit of the scheme for each contact mode
  // the scene's stages use, on the stiffest pair (tc = pi / omega_n; the tangential
  // spring with both disks' rotation has 1/m = 3 (1/m_i + 1/m_j), omega_t =
  // sqrt(3 kt / kn) omega_n, undamped). Beyond a single contact's limit every run is
  // unstable: refused. A dense packing's fastest modes are faster (measured in
  // docs/stability.md: unstable from about 0.5 of the single-contact limit with Gear,
  // 0.7 with Verlet): a warning from 0.4 (Gear) and 0.6 (Verlet).
  void check_time_step() {
    struct Mode { const char* name; double omega_dt, zeta; };
    const double h = sc_.dt_fraction * M_PI;
    std::vector<Mode> modes;
    const bool prepare = sc_.from_state.empty();
    if (prepare && sc_.shake) modes.push_back({"normal (shaking, undamped)", h, 0});
    if ((prepare && sc_.compress) || sc_.biaxial) modes.push_back({"normal (damped)", h, sc_.zeta});
    if (sc_.biaxial && sc_.mu > 0) modes.push_back({"tangential-rotational", h * std::sqrt(3 / sc_.kn_over_kt), 0});
    const bool gear = sim_.scheme == dem::Integrator::Gear;
    const double warn = gear ? 0.4 : 0.6;
    for (const Mode& m : modes) {
      const double limit = dem::stable_omega_dt(sim_.scheme, m.zeta);
      const double ratio = m.omega_dt / limit, max_fraction = sc_.dt_fraction / ratio;
      const std::string what = fmt::format(
          "[numerics] dt_fraction = {} is {:.2f} of the {} scheme's stability limit for a single contact's {} mode "
          "(dt_fraction {:.3f})", sc_.dt_fraction, ratio, sc_.integrator, m.name, max_fraction);
      if (ratio >= 1 && sc_.check_stability) {
        const int at = sc_.line_of("numerics.dt_fraction");
        const std::string line = at ? ":" + std::to_string(at) : "";
        throw SceneError(sc_.file + line + ": " + what + ": every run is unstable (check_stability = false runs it anyway)");
      }
      if (ratio > warn)
        log("warning: " + what + "; dense packings are unstable from about " + (gear ? "0.5" : "0.7") +
            " of it (docs/stability.md)");
    }
  }

  // Both diagonal components stress-controlled at sigma0 (mass and damping of the
  // cell mode from the scene), off-diagonal fixed.
  void stress_control_cell(bool axial_stress, double mass_ratio, double damping_ratio) {
    auto& c = sim_.cell;
    c.mode[0] = axial_stress ? Control::Stress : Control::Strain;
    c.mode[1] = c.mode[2] = Control::Strain;
    c.mode[3] = Control::Stress;
    c.rate = Mat2{};
    c.sigma_ext = {real(sc_.sigma0), 0, 0, real(sc_.sigma0)};
    c.mass = real(mass_ratio * total_mass_);
    // Critical damping of the cell mode for a packing of stiffness about kn.
    c.damping = real(damping_ratio * 2 * std::sqrt(double(c.mass) * sim_.contact.kn));
  }

  // --- stages ----------------------------------------------------------------
  // Whether the run enters stage s: a resumed run skips the stages it had finished and
  // re-enters the one it was in. *fresh: false when that stage's setup was done before
  // the checkpoint (its loop state was restored with it).
  bool enter(Stage s, bool* fresh) {
    *fresh = true;
    if (resume_at_) {
      if (s < *resume_at_) return false;
      *fresh = !(s == *resume_at_ && resume_ready_);
      resume_at_.reset();
    }
    stage_id_ = s;
    stage_ = stage_name(s);
    stage_ready_ = true;
    if (*fresh) { stage_step_ = 0; stage_t0_ = double(sim_.time); }
    return true;
  }

  // End of a stage: the checkpoint says the next one starts from its setup.
  void end_stage() {
    stage_id_ = Stage(int32_t(stage_id_) + 1);
    stage_ready_ = false;
    checkpoint();
  }

  void shake() {
    bool fresh;
    if (!enter(Stage::Shake, &fresh)) return;
    if (fresh) {
      sim_.model = {false, false, false, false};
      sim_.contact.mu = 0; sim_.contact.f0 = 0; sim_.contact.zeta = 0;
      random_velocities();
      sim_.cell.mode[0] = sim_.cell.mode[1] = sim_.cell.mode[2] = sim_.cell.mode[3] = Control::Strain;
      sim_.cell.rate = Mat2{};
      sim_.initialize();
    }
    const double t_unit = sc_.time_unit();
    const long steps = long(std::ceil(sc_.shake_time * t_unit / sim_.dt));
    const long every = std::max(1L, steps / 20);
    while (stage_step_ < steps) {
      stage_step_ += advance(std::min(steps - stage_step_, every - stage_step_ % every));
      if (stage_step_ % every == 0) record();
      progress(fmt::format("t {:.1f} / {:.1f}", double(stage_step_) * sim_.dt / t_unit, sc_.shake_time),
               double(stage_step_) / steps);
      step_done();
    }
    end_stage();
  }

  // Zero-mean Gaussian velocities with the scene's rms speed (seeded: seed + 1).
  void random_velocities() {
    std::mt19937_64 rng(uint64_t(sc_.seed) + 1);
    std::normal_distribution<double> G(0, 1);
    const int n = sim_.p.n;
    std::vector<double> vel(size_t(2 * n));
    double mx = 0, my = 0, msum = 0;
    auto rad = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim_.p.radius);
    for (int i = 0; i < n; ++i) {
      const double m = sim_.p.material.mass(rad(i));
      vel[2 * i] = G(rng); vel[2 * i + 1] = G(rng);
      mx += m * vel[2 * i]; my += m * vel[2 * i + 1]; msum += m;
    }
    double v2 = 0;
    for (int i = 0; i < n; ++i) {
      vel[2 * i] -= mx / msum; vel[2 * i + 1] -= my / msum;
      v2 += vel[2 * i] * vel[2 * i] + vel[2 * i + 1] * vel[2 * i + 1];
    }
    const double f = sc_.shake_velocity * sc_.mean_diameter / sc_.time_unit() / std::sqrt(v2 / n);
    const Mat2 hi = sim_.cell.h.inverse();
    auto v = Kokkos::create_mirror_view(sim_.p.v);
    for (int i = 0; i < n; ++i) {
      const dem::Vec2 sv = hi * dem::Vec2{real(f * vel[2 * i]), real(f * vel[2 * i + 1])};
      v(i, 0) = sv.x; v(i, 1) = sv.y;
    }
    Kokkos::deep_copy(sim_.p.v, v);
  }

  // Runs until stress, kinetic energy and unbalanced force meet the scene's criteria.
  void settle() {
    const long check = 200;
    for (;;) {
      stage_step_ += advance(check - stage_step_ % check);
      if (stage_step_ % check == 0 && equilibrated()) break;
      step_done();
    }
    record();
  }

  bool equilibrated() {
    const Mat2 st = sim_.last.stress();
    const double ds = std::max(std::abs(st.xx / sc_.sigma0 - 1), std::abs(st.yy / sc_.sigma0 - 1));
    const auto en = dem::energies(sim_.p, sim_.nl, sim_.cell, sim_.contact);
    const double ke = double(en.kinetic_translation + en.kinetic_rotation);
    const double ker = en.elastic > 0 ? ke / double(en.elastic) : 1;
    const double unb = double(dem::unbalanced_force(sim_.p, sim_.nl, sim_.cell, sim_.contact));
    if (stage_step_ % 2000 == 0) record();
    progress(fmt::format("|S/s0-1| {:.1e} ke/el {:.1e} unb {:.1e}", ds, ker, unb), -1);
    if (ds < sc_.stress_tolerance && ker < sc_.ke_ratio && unb < sc_.unbalanced) return true;
    if (double(sim_.time) - stage_t0_ > sc_.max_time * sc_.time_unit()) {
      log(fmt::format("{}: equilibrium criteria not met after time {} (|S/s0-1| {:.2e}, ke/el {:.2e}, unb {:.2e}); "
                      "continuing", stage_, sc_.max_time, ds, ker, unb));
      return true;
    }
    return false;
  }

  void compress() {
    bool fresh;
    if (!enter(Stage::Compress, &fresh)) return;
    if (fresh) {
      sim_.model = {false, false, false, true};
      sim_.contact.mu = 0; sim_.contact.f0 = 0; sim_.contact.zeta = real(sc_.zeta);
      stress_control_cell(true, sc_.cell_mass, sc_.cell_damping);
      sim_.cell.max_strain_rate = real(sc_.max_strain_rate / sc_.time_unit());
      sim_.initialize();
    }
    settle();
    sim_.cell.max_strain_rate = 0;
    end_stage();
  }

  // Bonds every contact and re-equilibrates at sigma0, then takes the strain reference
  // (skipped when the run starts from a snapshot taken during loading).
  void settle_for_loading() {
    bool fresh;
    if (!enter(Stage::Settle, &fresh)) return;
    if (fresh) {
      sim_.model = {true, sc_.cohesion > 0, true, sc_.zeta > 0};
      sim_.contact.mu = real(sc_.mu);
      sim_.contact.f0 = real(sc_.cohesion * sc_.mean_diameter * sc_.sigma0);
      sim_.contact.zeta = real(sc_.zeta);
      if (frame_.stage == "biaxial") {
        sim_.initialize();
        end_stage();
        return;
      }
      stress_control_cell(true, sc_.cell_mass, sc_.cell_damping);
      sim_.initialize();
      if (sc_.cohesion > 0) sim_.make_contacts_cohesive();
    }
    if (sc_.reequilibrate) settle();
    iso_ = measure();
    set_strain_reference();
    frame_.stage = "biaxial";
    write_state(opt_.outdir + "/state", "iso", sim_, frame_);
    end_stage();
  }

  void load() {
    bool fresh;
    if (!enter(Stage::Load, &fresh)) return;
    std::vector<double> snaps = sc_.snapshots;
    std::sort(snaps.begin(), snaps.end());
    if (fresh) {
      stress_control_cell(false, sc_.biaxial_cell_mass, sc_.biaxial_cell_damping);
      sim_.cell.rate.xx = real(-sc_.strain_rate(sc_.inertial_number) * frame_.h_ref.xx);
      sim_.cell.apply_rates();
      next_snap_ = 0;
      next_out_ = 0;
      while (next_snap_ < snaps.size() && snaps[next_snap_] <= eps11() + 1e-12) ++next_snap_;
    }
    const double e_end = sc_.final_strain;
    for (;;) {
      double next_event = std::min(next_out_, e_end);
      if (next_snap_ < snaps.size()) next_event = std::min(next_event, snaps[next_snap_]);
      advance(steps_before(next_event));
      const double e = eps11();
      if (e >= next_out_ - 1e-12 || e >= e_end) {
        const Row& row = record();
        next_out_ = e + sc_.output_strain;
        lateral_err_max_ = std::max(lateral_err_max_, std::abs(row.s22 - 1));
        if (row.q > peak_q_) {
          peak_q_ = row.q; peak_eps_ = row.eps11;
          write_state(opt_.outdir + "/state", "peak", sim_, frame_);
        }
      }
      if (next_snap_ < snaps.size() && e >= snaps[next_snap_] - 1e-12) {
        write_state(opt_.outdir + "/state", fmt::format("eps{:05.2f}", 100 * snaps[next_snap_]), sim_, frame_);
        ++next_snap_;
      }
      progress(fmt::format("eps11 {:.2f}% / {:.2f}%", 100 * e, 100 * e_end), e / e_end);
      if (e >= e_end) break;
      step_done();
    }
    write_state(opt_.outdir + "/state", "final", sim_, frame_);
    end_stage();
  }

  void set_strain_reference() {
    frame_.h_ref = sim_.cell.h;
    auto s = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim_.p.s);
    auto img = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim_.p.image);
    auto gid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim_.p.gid);
    frame_.s0.assign(size_t(2 * sim_.p.n), 0);
    for (int i = 0; i < sim_.p.n; ++i) {
      frame_.s0[2 * gid(i)] = s(i, 0) + img(i, 0);
      frame_.s0[2 * gid(i) + 1] = s(i, 1) + img(i, 1);
    }
  }

  // --- checkpoints -------------------------------------------------------------
  // After every step's output: a checkpoint when one is due or a stop was requested.
  void step_done() {
    const int sig = stop_signal();
    const bool due_steps = sc_.checkpoint_steps > 0 && sim_.steps % sc_.checkpoint_steps == 0;
    const bool due_time = sc_.checkpoint_minutes > 0 &&
                          std::chrono::duration<double>(Clock::now() - last_checkpoint_).count() >=
                              60 * sc_.checkpoint_minutes;
    if (!(sig || due_steps || due_time)) return;
    checkpoint();
    if (sig)
      throw Interrupted(sig, fmt::format("stopped by signal {} in stage {} at step {}; checkpoint {}; resume with: "
                                         "dem-biaxial --resume {}",
                                         sig, stage_, sim_.steps, checkpoint_path(opt_.outdir), opt_.outdir));
  }

  void checkpoint() {
    ckpt::Records r;
    put_simulation(r, sim_, frame_);
    r.put_text("run.scene", sc_.text);
    r.put_text("run.scene_file", sc_.file);
    r.put_text("run.backend", dem::ExecSpace::name());
    r.put_scalar("run.threads", int32_t(dem::ExecSpace().concurrency()));
    r.put_scalar("run.stage", int32_t(stage_id_));
    r.put_scalar("run.stage_ready", int32_t(stage_ready_));
    r.put("run.counters", std::vector<int64_t>{stage_step_, int64_t(next_snap_)}, {2});
    r.put("run.reals",
          std::vector<double>{stage_t0_, next_out_, peak_q_, peak_eps_, lateral_err_max_, total_mass_, solid_area_,
                              wall_seconds()},
          {8});
    std::vector<double> rows;
    std::string stages;
    for (const Row& row : rows_) {
      const auto v = row_values(row);
      rows.insert(rows.end(), v.begin(), v.end());
      stages += row.stage + "\n";
    }
    r.put("run.rows", rows, {rows_.size(), kRowValues});
    r.put_text("run.row_stages", stages);
    r.put("run.iso", row_values(iso_), {kRowValues});
    r.put_text("run.csv", csv_);
    write_checkpoint(checkpoint_path(opt_.outdir), r);
    last_checkpoint_ = Clock::now();
  }

  void restore(const ckpt::Records& r) {
    get_simulation(r, sim_, frame_);
    const int32_t st = r.scalar<int32_t>("run.stage");
    if (st < int32_t(Stage::Shake) || st > int32_t(Stage::Done)) r.fail("record 'run.stage' out of range");
    resume_at_ = Stage(st);
    resume_ready_ = r.scalar<int32_t>("run.stage_ready") != 0;
    const auto c = r.get<int64_t>("run.counters", 1);
    const auto x = r.get<double>("run.reals", 1);
    const auto rows = r.get<double>("run.rows", 2);
    const auto iso = r.get<double>("run.iso", 1);
    std::istringstream stages(r.text("run.row_stages"));
    if (c.size() != 2 || x.size() != 8 || iso.size() != kRowValues || rows.size() % kRowValues)
      r.fail("run records have the wrong size");
    stage_step_ = c[0];
    next_snap_ = size_t(c[1]);
    stage_t0_ = x[0]; next_out_ = x[1]; peak_q_ = x[2]; peak_eps_ = x[3]; lateral_err_max_ = x[4];
    total_mass_ = x[5]; solid_area_ = x[6]; wall_before_ = x[7];
    for (size_t k = 0; k < rows.size(); k += kRowValues) {
      std::string name;
      if (!std::getline(stages, name)) r.fail("record 'run.row_stages' is short");
      rows_.push_back(row_from(name, &rows[k]));
    }
    iso_ = row_from("settle", iso.data());
    csv_ = r.text("run.csv");
    const std::string backend = r.text("run.backend");
    const int32_t threads = r.scalar<int32_t>("run.threads");
    // The host backends (Serial, OpenMP on any thread count) give the same bits; a device
    // backend sums in another order.
    if (backend != dem::ExecSpace::name())
      log(fmt::format("note: the checkpoint was written by {} with {} threads, this run uses {} with {}; the "
                      "continuation may differ from an uninterrupted run at round-off level (Serial and "
                      "OpenMP on any thread count agree bit for bit)",
                      backend, threads, dem::ExecSpace::name(), dem::ExecSpace().concurrency()));
    progress_steps_ = sim_.steps;
    log(fmt::format("resuming at step {} (stage {})", sim_.steps, stage_name(*resume_at_)));
  }

  double wall_seconds() const {
    return wall_before_ + std::chrono::duration<double>(Clock::now() - start_).count();
  }

  // Up to `limit` steps (at least one) in one call of sim_.run, which fuses the particle
  // passes of consecutive steps: never past the next step-count checkpoint or blow-up
  // check, which stay where single steps would put them. Returns the steps taken. The
  // check for a blown-up integration, every kCheckEvery steps: a non-finite stress or an
  // overlap larger than the smaller radius stops the run after a last snapshot.
  static constexpr long kCheckEvery = 100;
  long advance(long limit) {
    long k = std::min(limit, kCheckEvery - sim_.steps % kCheckEvery);
    if (sc_.checkpoint_steps > 0) k = std::min(k, sc_.checkpoint_steps - sim_.steps % sc_.checkpoint_steps);
    k = std::max(1L, k);
    std::string cause;
    try {
      sim_.run(k);
    } catch (const std::exception& e) {
      cause = e.what();
    }
    if (cause.empty()) {
      if (sim_.steps % kCheckEvery) return k;
      const Mat2 st = sim_.last.stress();
      if (!std::isfinite(double(st.xx + st.xy + st.yx + st.yy)) || !std::isfinite(double(sim_.cell.h.det())))
        cause = "non-finite stress or cell";
      else if (const double ov = double(dem::max_relative_overlap(sim_.p, sim_.nl, sim_.cell)); ov > 1)
        cause = fmt::format("overlap of {:.3g} radii", ov);
      if (cause.empty()) return k;
    }
    write_state(opt_.outdir + "/state", "blowup", sim_, frame_);
    throw std::runtime_error(fmt::format(
        "numerical instability in stage {} at step {} (time {:.6g}): {}; the time step is probably above the "
        "stability limit ([numerics] dt_fraction = {}). Last state: {}/state/blowup",
        stage_, sim_.steps, double(sim_.time), cause, sc_.dt_fraction, opt_.outdir));
  }

  // Steps of loading that surely leave eps11 below `target` (eps11 grows by epsdot dt a
  // step; one step short for rounding), at least one.
  long steps_before(double target) const {
    const double de = sc_.strain_rate(sc_.inertial_number) * double(sim_.dt);
    if (!(de > 0)) return 1;
    return std::max(1L, long(std::min(1e9, std::floor((target - eps11()) / de))) - 1);
  }

  // --- measurement and output --------------------------------------------------
  double eps11() const { return 1 - double(sim_.cell.h.xx / frame_.h_ref.xx); }

  Row measure() {
    Row r;
    r.stage = stage_;
    r.step = sim_.steps;
    r.time = double(sim_.time) / sc_.time_unit();
    r.eps11 = eps11();
    r.eps22 = 1 - double(sim_.cell.h.yy / frame_.h_ref.yy);
    r.epsv = r.eps11 + r.eps22;
    const Mat2 st = sim_.last.stress();
    r.s11 = st.xx / sc_.sigma0; r.s22 = st.yy / sc_.sigma0;
    r.s12 = 0.5 * (st.xy + st.yx) / sc_.sigma0;
    r.q = r.s11 - r.s22;
    r.e = void_ratio(double(sim_.cell.area()), solid_area_);
    const auto co = dem::coordination(sim_.p, sim_.nl, sim_.model.friction && sim_.contact.mu > 0 ? 2 : 3);
    r.z = double(co.z); r.z_nr = double(co.z_no_rattlers);
    r.contacts = co.contacts;
    r.cohesive = sim_.last.cohesive;
    r.broken = sim_.bonds_broken;
    const auto en = dem::energies(sim_.p, sim_.nl, sim_.cell, sim_.contact);
    r.ke = double(en.kinetic_translation + en.kinetic_rotation) / (sc_.sigma0 * sc_.mean_diameter * sc_.mean_diameter);
    return r;
  }

  const Row& record() {
    rows_.push_back(measure());
    const Row& r = rows_.back();
    csv_ += fmt::format("{},{},{:.10g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{:.6g},{:.6g},{},{},{},{:.6g}\n",
                        r.stage, r.step, r.time, r.eps11, r.eps22, r.epsv, r.s11, r.s22, r.s12, r.q, r.e, r.z,
                        r.z_nr, r.contacts, r.cohesive, r.broken, r.ke);
    write_atomic(opt_.outdir + "/timeseries.csv", kHeader + csv_);
    return r;
  }

  void log(const std::string& msg) {
    if (tty_) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "%s\n", msg.c_str());
  }

  // A line redrawn on a terminal; a log line every progress_seconds otherwise.
  void progress(const std::string& what, double fraction) {
    const auto now = Clock::now();
    const double period = tty_ ? 0.5 : sc_.progress_seconds;
    if (std::chrono::duration<double>(now - last_progress_).count() < period) return;
    const double wall = std::chrono::duration<double>(now - start_).count();
    const double rate = double(sim_.steps - progress_steps_) * sim_.p.n /
                        std::max(1e-9, std::chrono::duration<double>(now - last_progress_).count());
    last_progress_ = now;
    progress_steps_ = sim_.steps;
    std::string eta = "";
    if (fraction > 0) {
      if (stage_ != eta_stage_) { eta_stage_ = stage_; eta_t0_ = wall; eta_f0_ = fraction; }
      const double df = fraction - eta_f0_;
      if (df > 1e-6) eta = fmt::format(" ETA {:.0f}s", (wall - eta_t0_) / df * (1 - fraction));
    }
    const std::string line = fmt::format("[{}] {}  {:.2e} particle-steps/s  wall {:.0f}s{}", stage_, what, rate, wall, eta);
    if (tty_) std::fprintf(stderr, "\r\033[K%s", line.c_str());
    else std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
  }

  void finish() {
    if (tty_) std::fprintf(stderr, "\r\033[K");
    const double wall = wall_seconds();
    SummaryFields sum{{"particles", int64_t(sim_.p.n)},
                      {"iso.e", iso_.e}, {"iso.z", iso_.z}, {"iso.z_no_rattlers", iso_.z_nr},
                      {"iso.s11", iso_.s11}, {"iso.s22", iso_.s22}};
    std::vector<CurvePoint> curve;
    const Row* last = nullptr;
    for (const auto& r : rows_)
      if (r.stage == "biaxial") { curve.push_back({r.eps11, r.q}); last = &r; }
    if (last) {
      const CurveMeasures m = curve_measures(curve);
      const Row& f = *last;
      sum.insert(sum.end(), {{"peak.eps11", m.peak_eps11}, {"peak.q_over_s0", m.peak_q},
                             {"residual.q_over_s0", m.residual_q}, {"residual.onset_eps11", m.onset_eps11},
                             {"final.eps11", f.eps11}, {"final.eps22", f.eps22}, {"final.epsv", f.epsv},
                             {"final.e", f.e}, {"final.z", f.z}, {"final.z_no_rattlers", f.z_nr},
                             {"final.q_over_s0", f.q}, {"final.n_cohesive", int64_t(f.cohesive)},
                             {"final.n_broken", int64_t(f.broken)},
                             {"control.lateral_stress_error_max", lateral_err_max_}});
    }
    sum.insert(sum.end(), {{"wall_seconds", wall}, {"steps", int64_t(sim_.steps)}, {"dt", double(sim_.dt) / sc_.time_unit()},
                           {"particle_steps_per_second", wall > 0 ? double(sim_.steps) * sim_.p.n / wall : 0.0},
                           {"backend", std::string(dem::ExecSpace::name())},
                           {"threads", int64_t(dem::ExecSpace().concurrency())},
                           {"real", std::string(sizeof(real) == 8 ? "double" : "float")},
                           {"scene_file", sc_.file}});
    write_atomic(opt_.outdir + "/summary.json", summary_json(sum, sc_));
    log(fmt::format("done: {} steps, {:.1f} s wall, {:.3g} particle-steps/s; results in {}", sim_.steps, wall,
                    double(sim_.steps) * sim_.p.n / wall, opt_.outdir));
    if (opt_.figures && !opt_.figure_script.empty()) {
      const std::string cmd = opt_.python + " '" + opt_.figure_script + "' '" + opt_.outdir + "'";
      if (std::system(cmd.c_str()) != 0) log("warning: figure generation failed (" + cmd + ")");
    }
  }

  const Scene& sc_;
  const RunOptions& opt_;
  dem::Simulation sim_;
  RunFrame frame_;
  std::string stage_ = "setup";
  Stage stage_id_ = Stage::Shake;
  bool stage_ready_ = false;          // the stage's setup is done, its loop state valid
  long stage_step_ = 0;               // steps taken in the current stage
  double stage_t0_ = 0;               // time at the start of the current stage
  size_t next_snap_ = 0;              // loading: next snapshot strain (index)
  double next_out_ = 0;               // loading: strain of the next timeseries row
  std::optional<Stage> resume_at_;    // a resumed run re-enters this stage
  bool resume_ready_ = false;
  double wall_before_ = 0;            // wall time before the resumed checkpoint
  Clock::time_point last_checkpoint_{};
  std::vector<Row> rows_;
  std::string csv_;
  Row iso_{};
  double total_mass_ = 0, solid_area_ = 0;
  double peak_q_ = -1e300, peak_eps_ = 0, lateral_err_max_ = 0;
  Clock::time_point start_, last_progress_{};
  long progress_steps_ = 0;
  bool tty_ = false;
  std::string eta_stage_;
  double eta_t0_ = 0, eta_f0_ = 0;
};

}  // namespace

int run_biaxial(const Scene& scene, const RunOptions& opt) {
  Runner r(scene, opt);
  return r.run();
}

}  // namespace app
