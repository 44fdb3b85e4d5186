#include "adapters/aero/strip_server.hpp"

#include "adapters/aero/case_aero_inputs.hpp"
#include "adapters/state_file.hpp"

#include "case.pb.h"
#include "hub/protocol/layout.hpp"
#include "solvers/aero/strip/airfoil_table.hpp"
#include "solvers/aero/strip/inflow.hpp"
#include "solvers/aero/strip/rotor.hpp"
#include "solvers/aero/strip/strip_state.hpp"
#include "solvers/aero/strip/strip_surface.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace swashplate::adapters {

namespace {

namespace kin = protocol::kinematics;
namespace lds = protocol::loads;
using Eigen::Vector3d;

constexpr double kDeg = std::numbers::pi / 180.0;
// Sample stations for the per-section channels: r/R of the first surface, and their channel tags.
constexpr double kInflowTolerance = 1e-12;  // -, on the inflow ratio: far below any output's precision
constexpr int kMaxInflowIterations = 50;

Vector3d vec(const casefile::Vec3& v) { return {v.x(), v.y(), v.z()}; }

// Everything the server carries from one step to the next besides the sections' own states (in
// each StripSurface). checkpoint() writes all of it and restore() reads all of it back, so that a
// restored server continues bit for bit: the warm start of the inflow iteration moves the converged
// inflow in its last bits, so it is state too.
struct Carried {
  double lambda_i = 0.05;        // -, uniform/mean induced inflow, warm start of the next step
  double slope = std::nan("");   // -, d(residual)/d(lambda_i) of the last secant step, or NaN
  std::array<std::pair<double, double>, 3> history{};  // (t s, lambda_i) of the last converged steps, newest first
  int history_count = 0;
  bool inflow_converged = true;
  bool warned = false;           // the non-convergence warning is given once per run
  strip::PittPetersState pitt_peters;
  bool pitt_peters_ready = false;
  double last_time = 0.0;        // s, time of the kinematics last evaluated
};

// Checkpoint file of one strip participant: <directory>/<name>.strip-state, a state::StateBlob of
// this kind and version (bump the version whenever the fields below change).
constexpr std::string_view kStateKind = "strip-aero-server";
constexpr std::uint32_t kStateVersion = 1;

// Everything a rotor-level sum needs from one evaluation of all surfaces.
struct Evaluation {
  strip::RotorPerformance performance;
  double cs = 0.0;  // -, sum of r sin psi dC_T (Pitt-Peters forcing)
  double cc = 0.0;  // -, sum of r cos psi dC_T
};

class StripServer final : public runtime::Server {
 public:
  StripServer(const casefile::Case& c, const casefile::Participant& p)
      : name_(p.name()), airfoils_(c, fmt::format("participant '{}' (model strip)", p.name())), gust_(c.flight()) {
    const casefile::StripAero& cfg = p.strip_aero();
    const casefile::FlightCondition& flight = c.flight();
    atmosphere_.density = flight.density() > 0 ? flight.density() : 1.225;
    atmosphere_.speed_of_sound = flight.speed_of_sound() > 0 ? flight.speed_of_sound() : 340.3;
    atmosphere_.viscosity = flight.viscosity() > 0 ? flight.viscosity() : 1.81e-5;
    free_stream_ = vec(flight.free_stream());

    if (!casefile::StripInflow_IsValid(cfg.inflow()) || !casefile::StripUnsteady_IsValid(cfg.unsteady()))
      fail("strip_aero.inflow or strip_aero.unsteady has an unknown enum value");
    inflow_ = cfg.inflow() == casefile::STRIP_INFLOW_UNSPECIFIED ? casefile::UNIFORM_MOMENTUM : cfg.inflow();
    options_.unsteady = cfg.unsteady() == casefile::WAGNER ? strip::UnsteadyModel::kWagner
                                                           : strip::UnsteadyModel::kQuasiSteady;
    options_.non_circulatory = !cfg.omit_apparent_mass();
    if (cfg.keep_pitch_damping() && !cfg.omit_apparent_mass())
      fail("strip_aero.keep_pitch_damping needs omit_apparent_mass: true (the apparent-mass moment already "
           "contains the pitch damping), found omit_apparent_mass false");
    options_.pitch_damping_only = cfg.keep_pitch_damping();
    tip_loss_ = cfg.tip_loss();
    root_cutout_ = cfg.root_cutout();

    if (!(cfg.radius() > 0.0)) fail(fmt::format("strip_aero.radius must be > 0 m, found {}", cfg.radius()));
    // Every inflow model and every coefficient is scaled by the tip speed, so the speed is needed.
    if (!(cfg.rotor_speed() > 0.0))
      fail(fmt::format("strip_aero.rotor_speed must be > 0 rad/s (about +rotor_axis), found {}", cfg.rotor_speed()));
    if (!(root_cutout_ >= 0.0 && root_cutout_ < 1.0))
      fail(fmt::format("strip_aero.root_cutout must be in [0, 1) (r_root / R), found {}", root_cutout_));
    try {
      disk_ = rotorDisk(cfg.rotor_axis(), cfg.azimuth_reference(), cfg.hub_center(), cfg.radius(), cfg.rotor_speed(),
                        "strip_aero");
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
    blades_ = cfg.blades() > 0 ? static_cast<int>(cfg.blades()) : p.surfaces_size();
    if (p.surfaces_size() < 1) fail("model strip needs at least one surface");

    for (const std::string& surface_name : p.surfaces()) {
      const casefile::Surface* surface = nullptr;
      for (const auto& s : c.surfaces())
        if (s.name() == surface_name) surface = &s;
      if (surface == nullptr) fail(fmt::format("surface '{}' is not defined in the case", surface_name));
      std::vector<strip::StationGeometry> stations;
      for (int k = 0; k < surface->stations_size(); ++k) {
        const casefile::Station& st = surface->stations(k);
        stations.push_back({st.span_start(), st.span_end(), st.chord(), st.twist_deg() * kDeg,
                            &airfoils_.table(st.airfoil(), surface_name, k)});
      }
      surfaces_.push_back({surface_name, strip::StripSurface(stations, atmosphere_, options_), {}, {}, {}});
    }
    // Sample stations: nearest strip mid-span to each r/R on the first surface.
    const auto& first = surfaces_.front().surface.stations();
    for (const double r : kSampleRadii) {
      std::size_t best = 0;
      for (std::size_t i = 1; i < first.size(); ++i) {
        const auto distance = [&](std::size_t j) {
          return std::abs(0.5 * (first[j].span_start + first[j].span_end) / disk_.radius - r);
        };
        if (distance(i) < distance(best)) best = i;
      }
      samples_.push_back(best);
    }
    sample_inflow_.assign(samples_.size(), 0.0);
  }

  std::string model() const override { return "strip"; }
  std::vector<protocol::Channel> sensorChannels() const override { return stripChannels(); }

  void initialize(const runtime::StepInputs& in, runtime::StepOutputs& out) override {
    evaluate(in, 0.0, out);
  }

  // The step is from the kinematics last evaluated to these: t_n -> t_n+1 in both schemes (the
  // parallel scheme's step 0 sees kinematics(0) again, a zero step evaluated from steady flow).
  void advance(const runtime::StepContext&, const runtime::StepInputs& in, runtime::StepOutputs& out) override {
    evaluate(in, in.time - carried_.last_time, out);
  }

  // At a step boundary: every section's Wagner (and dynamic-stall) states, the inflow states
  // (uniform/Drees lambda_i with its warm start, Pitt-Peters) and the time last evaluated.
  void checkpoint(const std::filesystem::path& directory) override {
    state::StateBlobWriter out(kStateKind, kStateVersion);
    out.u64(surfaces_.size());
    for (const Surface& s : surfaces_) strip::writeState(out, s.surface.saveState());
    out.f64(carried_.lambda_i);
    out.f64(carried_.slope);
    for (const auto& [t, li] : carried_.history) {
      out.f64(t);
      out.f64(li);
    }
    out.u64(static_cast<std::uint64_t>(carried_.history_count));
    out.flag(carried_.inflow_converged);
    out.flag(carried_.warned);
    strip::writeState(out, carried_.pitt_peters);
    out.flag(carried_.pitt_peters_ready);
    out.f64(carried_.last_time);
    writeStateFile(statePath(directory), out.bytes(), name_);
  }

  // Reads everything before changing anything: a refused file leaves the server as it was.
  void restore(const std::filesystem::path& directory) override {
    const std::filesystem::path file = statePath(directory);
    const std::vector<std::uint8_t> bytes = readStateFile(file, name_);
    state::StateBlobReader in(bytes, kStateKind, kStateVersion, file.string());
    in.count("surface count", surfaces_.size());
    std::vector<strip::StripSurfaceState> sections;
    for (const Surface& s : surfaces_) sections.push_back(strip::readStripSurfaceState(in, s.surface.stations().size()));
    Carried c;
    c.lambda_i = in.f64("lambda_i");
    c.slope = in.f64("secant slope");
    for (auto& [t, li] : c.history) {
      t = in.f64("lambda_i history time");
      li = in.f64("lambda_i history value");
    }
    c.history_count = static_cast<int>(in.u64("lambda_i history count"));
    if (c.history_count < 0 || c.history_count > 3)
      throw state::StateBlobError(fmt::format("{}: lambda_i history count {} is not 0..3", file.string(), c.history_count));
    c.inflow_converged = in.flag("inflow converged");
    c.warned = in.flag("warned");
    c.pitt_peters = strip::readPittPetersState(in);
    c.pitt_peters_ready = in.flag("pitt_peters ready");
    c.last_time = in.f64("last time");
    in.finish();
    for (std::size_t j = 0; j < surfaces_.size(); ++j) surfaces_[j].surface.restoreState(sections[j]);
    carried_ = c;
  }

 private:
  // Where a station is on the disk this step (r/R, azimuth), found once per step: the inflow
  // iteration evaluates the same kinematics several times.
  struct DiskPlace {
    double r = 0.0;          // -, r/R
    double r_cos_psi = 0.0;  // -, (r/R) cos psi
    double r_sin_psi = 0.0;  // -, (r/R) sin psi
  };

  struct Surface {
    std::string name;
    strip::StripSurface surface;
    std::vector<strip::StationKinematics> kinematics;
    std::vector<strip::NodeLoad> loads;
    std::vector<DiskPlace> places;
  };

  std::filesystem::path statePath(const std::filesystem::path& directory) const {
    return directory / (name_ + ".strip-state");
  }

  [[noreturn]] void fail(const std::string& message) const {
    throw std::invalid_argument(fmt::format("participant '{}' (model strip): {}", name_, message));
  }



  void decode(const runtime::StepInputs& in) {
    for (Surface& s : surfaces_) {
      const std::vector<double>& data = in.surfaces.at(s.name);
      const std::size_t n = s.surface.stations().size();
      if (data.size() != n * kin::kStride)
        throw std::runtime_error(fmt::format("kinematics of surface '{}' have {} values, expected {} stations x {}",
                                             s.name, data.size(), n, kin::kStride));
      s.kinematics.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        const double* d = data.data() + i * kin::kStride;
        strip::StationKinematics& k = s.kinematics[i];
        k.position = read3(d + kin::kPosition);
        k.orientation = unitOrientation(d + kin::kOrientation, s.name, i);
        k.velocity = read3(d + kin::kVelocity);
        k.angular_velocity = read3(d + kin::kAngularVelocity);
        k.acceleration = read3(d + kin::kAcceleration);
        k.angular_acceleration = read3(d + kin::kAngularAcceleration);
      }
      s.surface.setKinematics(s.kinematics);
      s.places.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        DiskPlace& place = s.places[i];
        disk_.inPlane(s.kinematics[i].position, place.r_cos_psi, place.r_sin_psi);
        place.r = std::sqrt(place.r_cos_psi * place.r_cos_psi + place.r_sin_psi * place.r_sin_psi);
      }
    }
  }

  // Evaluates every surface from the committed states at `field` and sums the rotor loads; the
  // states are committed once the inflow iteration has settled (evaluate()).
  Evaluation run(const Vector3d& wind, const strip::InducedVelocityField* field, double dt) {
    std::vector<Vector3d>& positions = positions_;
    std::vector<strip::NodeLoad>& loads = loads_;
    positions.clear();
    loads.clear();
    Evaluation e;
    const double vt = disk_.tipSpeed();
    const double scale = atmosphere_.density * disk_.area() * vt * vt;
    for (std::size_t j = 0; j < surfaces_.size(); ++j) {
      Surface& s = surfaces_[j];
      const auto& results = s.surface.evaluate(wind, field, dt);
      s.loads.resize(results.size());
      for (std::size_t i = 0; i < results.size(); ++i) {
        const strip::SectionResult& r = results[i];
        const DiskPlace& place = s.places[i];
        strip::NodeLoad load{r.loads.force, r.loads.torque};
        if (tip_loss_) {
          // Prandtl: the circulatory lift of a finite number of blades falls to zero at the tip.
          const double f =
              strip::prandtlLossFactorFromSine(blades_, place.r, root_cutout_, inflowSine(s, i, wind, field));
          const Vector3d lift_direction = r.flow.flow_direction.cross(r.flow.span_axis);
          load.force -= (1.0 - f) * s.surface.stations()[i].width() * r.loads.lift_circulatory * lift_direction;
        }
        s.loads[i] = load;
        positions.push_back(s.kinematics[i].position);
        loads.push_back(load);
        const double dct = load.force.dot(disk_.axis) / scale;
        e.cs += place.r_sin_psi * dct;
        e.cc += place.r_cos_psi * dct;
      }
    }
    e.performance = strip::rotorPerformance(positions, loads, disk_, atmosphere_.density);
    for (std::size_t k = 0; k < samples_.size(); ++k) {
      const Vector3d& x = surfaces_.front().kinematics[samples_[k]].position;
      const Vector3d air = wind + (field != nullptr ? field->velocityAt(x) : Vector3d::Zero());
      sample_inflow_[k] = -air.dot(disk_.axis) / vt;
    }
    return e;
  }

  // |sin| of the inflow angle at a station for the Prandtl factor: the angle of the air through the
  // disk relative to the section's in-plane motion (atan(lambda / r) in hover), as components.
  double inflowSine(const Surface& s, std::size_t i, const Vector3d& wind,
                    const strip::InducedVelocityField* field) const {
    const strip::StationKinematics& k = s.kinematics[i];
    const Vector3d air = wind + (field != nullptr ? field->velocityAt(k.position) : Vector3d::Zero());
    const Vector3d u = air - k.velocity;
    const double through = -u.dot(disk_.axis);  // down through the disk
    const double in_plane = std::max((u - u.dot(disk_.axis) * disk_.axis).norm(), 1e-12);
    return std::abs(through) / std::sqrt(through * through + in_plane * in_plane);
  }

  void evaluate(const runtime::StepInputs& in, double dt, runtime::StepOutputs& out) {
    decode(in);
    const Vector3d wind = free_stream_ + gust_.at(in.time);
    const double vt = disk_.tipSpeed();
    const double axial = wind.dot(disk_.axis);
    const double mu_z = -axial / vt;
    const double mu = (wind - axial * disk_.axis).norm() / vt;
    Evaluation e;
    double mean_inflow = 0.0;
    if (inflow_ == casefile::NO_INFLOW) {
      e = run(wind, nullptr, dt);
    } else if (inflow_ == casefile::PITT_PETERS && dt > 0.0 && carried_.pitt_peters_ready) {
      e = advancePittPeters(wind, mu, mu_z, dt);
      mean_inflow = carried_.pitt_peters.lambda_0;
    } else {
      e = momentum(wind, mu, mu_z, dt, in.time);
      mean_inflow = carried_.lambda_i;
      if (inflow_ == casefile::PITT_PETERS) {
        e = steadyPittPeters(wind, mu, mu_z, dt);
        mean_inflow = carried_.pitt_peters.lambda_0;
      }
    }
    carried_.last_time = in.time;
    for (Surface& s : surfaces_) s.surface.commit();  // the states of the last (accepted) evaluation

    for (const Surface& s : surfaces_) {
      std::vector<double> data(s.loads.size() * lds::kStride);
      for (std::size_t i = 0; i < s.loads.size(); ++i) {
        double* d = data.data() + i * lds::kStride;
        for (int a = 0; a < 3; ++a) {
          d[lds::kForce + a] = s.loads[i].force[a];
          d[lds::kMoment + a] = s.loads[i].moment[a];
        }
      }
      out.surfaces[s.name] = std::move(data);
    }
    const auto& p = e.performance;
    out.sensors = {p.thrust, p.torque, p.power, p.ct, p.cq, mean_inflow};
    const auto& results = surfaces_.front().surface.results();
    for (std::size_t k = 0; k < samples_.size(); ++k) {
      const strip::SectionResult& r = results[samples_[k]];
      out.sensors.insert(out.sensors.end(), {r.loads.alpha_effective / kDeg, r.flow.mach, r.loads.coefficients.cl,
                                             r.loads.coefficients.cd, sample_inflow_[k]});
    }
  }

  // Uniform (Glauert) or Drees inflow, consistent with this instant's thrust: secant iteration on
  // lambda_i - C_T(lambda_i) / (2 sqrt(mu^2 + (mu_z + lambda_i)^2)), warm-started from the last step.
  Evaluation momentum(const Vector3d& wind, double mu, double mu_z, double dt, double time) {
    Evaluation e;
    const auto residual = [&](double li) {
      const double lambda = mu_z + li;
      if (inflow_ == casefile::DREES_LINEAR) {
        const strip::LinearInflowField field(disk_, li, strip::dreesGradients(mu, lambda));
        e = run(wind, &field, dt);
      } else {
        const strip::UniformInflowField field(disk_, li);
        e = run(wind, &field, dt);
      }
      return li - e.performance.ct / (2.0 * std::max(std::hypot(mu, lambda), 1e-12));
    };
    // Converged when the next correction would be below the tolerance: |r| / slope <= tol, with
    // the slope of the last secant step (about 1.3; 1 before there is one).
    const auto converged = [&](double r) {
      return std::abs(r) <= kInflowTolerance * (std::isfinite(carried_.slope) && carried_.slope > 0.0 ? carried_.slope : 1.0);
    };
    double x0 = predictedLambdaI(time);
    double r0 = residual(x0);
    carried_.inflow_converged = converged(r0);
    double x1 = x0;
    double r1 = r0;
    if (!carried_.inflow_converged) {
      // Second point: a Newton step with the last secant slope (it changes little from step to
      // step); 1e-3 away before there is one.
      x1 = std::isfinite(carried_.slope) && carried_.slope > 0.0 ? x0 - r0 / carried_.slope : x0 + 1e-3;
      r1 = residual(x1);
      carried_.inflow_converged = converged(r1);
      for (int it = 0; it < kMaxInflowIterations && !carried_.inflow_converged && r1 != r0; ++it) {
        const double x2 = x1 - r1 * (x1 - x0) / (r1 - r0);
        x0 = x1;
        r0 = r1;
        x1 = x2;
        r1 = residual(x1);
        if (r1 != r0 && x1 != x0) carried_.slope = (r1 - r0) / (x1 - x0);
        carried_.inflow_converged = converged(r1);
      }
    }
    if (!std::isfinite(x1))
      throw std::runtime_error(fmt::format("participant '{}': momentum inflow iteration diverged (C_T = {})", name_,
                                           e.performance.ct));
    if (!carried_.inflow_converged && !carried_.warned) {
      spdlog::warn("{}: momentum inflow not converged to {} in {} iterations (lambda_i = {}); continuing", name_,
                   kInflowTolerance, kMaxInflowIterations, x1);
      carried_.warned = true;
    }
    carried_.lambda_i = x1;
    rememberLambdaI(time, x1);
    return e;
  }

  // Warm start of the inflow iteration: lambda_i extrapolated in time through the last three
  // converged steps (Lagrange, quadratic). In steady forward flight at 1-degree steps that leaves a
  // correction of a few 1e-9 (scripts/bench aero-strip: median 3.5e-9), which the Newton step with
  // the last slope takes to below the 1e-12 tolerance. Fewer points: linear, then constant.
  double predictedLambdaI(double time) const {
    const int n = std::min(carried_.history_count, 3);
    if (n == 0) return carried_.lambda_i;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      double w = 1.0;
      for (int j = 0; j < n; ++j)
        if (j != i) w *= (time - carried_.history[j].first) / (carried_.history[i].first - carried_.history[j].first);
      sum += w * carried_.history[i].second;
    }
    return std::isfinite(sum) ? sum : carried_.lambda_i;
  }

  // A repeated time (the same step evaluated again) replaces its entry instead of adding one.
  void rememberLambdaI(double time, double lambda_i) {
    if (carried_.history_count > 0 && time <= carried_.history[0].first) {
      carried_.history[0] = {time, lambda_i};
      return;
    }
    carried_.history[2] = carried_.history[1];
    carried_.history[1] = carried_.history[0];
    carried_.history[0] = {time, lambda_i};
    carried_.history_count = std::min(carried_.history_count + 1, 3);
  }

  // Pitt-Peters at rest: L^-1 {lambda} = (C_T, C_s, C_c), by fixed point from the momentum solution.
  Evaluation steadyPittPeters(const Vector3d& wind, double mu, double mu_z, double dt) {
    strip::PittPetersState state;
    state.lambda_0 = carried_.lambda_i;
    Evaluation e;
    for (int it = 0; it < kMaxInflowIterations; ++it) {
      const strip::PittPetersField field(disk_, state);
      e = run(wind, &field, dt);
      const Eigen::Vector3d forcing(e.performance.ct, e.cs, e.cc);
      strip::PittPetersState next = pitt_peters_.steady(forcing, mu, mu_z, state);
      next.forcing = forcing;
      next.has_forcing = true;
      const double change = std::abs(next.lambda_0 - state.lambda_0) + std::abs(next.lambda_s - state.lambda_s) +
                            std::abs(next.lambda_c - state.lambda_c);
      if (change <= kInflowTolerance) {
        state = next;
        break;
      }
      // Half relaxation: the plain loads/inflow map has slope about -0.6 in hover (slow, alternating).
      next.lambda_0 = 0.5 * (next.lambda_0 + state.lambda_0);
      next.lambda_s = 0.5 * (next.lambda_s + state.lambda_s);
      next.lambda_c = 0.5 * (next.lambda_c + state.lambda_c);
      state = next;
    }
    carried_.pitt_peters = state;
    carried_.pitt_peters_ready = true;
    return e;
  }

  // One implicit (trapezoidal) Pitt-Peters step whose forcing at t_n+1 is made consistent with
  // the loads computed from the new states, by fixed-point iteration.
  Evaluation advancePittPeters(const Vector3d& wind, double mu, double mu_z, double dt) {
    strip::PittPetersState guess = carried_.pitt_peters;
    strip::PittPetersState next = guess;
    Evaluation e;
    for (int it = 0; it < kMaxInflowIterations; ++it) {
      const strip::PittPetersField field(disk_, guess);
      e = run(wind, &field, dt);
      next = pitt_peters_.advance(carried_.pitt_peters, Eigen::Vector3d(e.performance.ct, e.cs, e.cc), mu, mu_z,
                                  disk_.omega * dt);
      const double change = std::abs(next.lambda_0 - guess.lambda_0) + std::abs(next.lambda_s - guess.lambda_s) +
                            std::abs(next.lambda_c - guess.lambda_c);
      guess = next;
      if (change <= kInflowTolerance) break;
    }
    carried_.pitt_peters = next;
    return e;
  }

  std::string name_;
  CaseAirfoils airfoils_;  // stable table addresses for the solver
  Gust gust_;
  strip::Atmosphere atmosphere_;
  strip::SectionOptions options_;
  strip::RotorDisk disk_;
  int blades_ = 1;
  bool tip_loss_ = false;
  double root_cutout_ = 0.0;
  casefile::StripInflow inflow_ = casefile::UNIFORM_MOMENTUM;
  Vector3d free_stream_ = Vector3d::Zero();
  std::vector<Surface> surfaces_;
  std::vector<std::size_t> samples_;
  std::vector<double> sample_inflow_;
  std::vector<Vector3d> positions_;       // run(): every station's position, reused between calls
  std::vector<strip::NodeLoad> loads_;    // run(): every station's load, same order
  strip::PittPetersInflow pitt_peters_;
  Carried carried_;
};

}  // namespace

std::vector<protocol::Channel> stripChannels() {
  std::vector<protocol::Channel> channels = rotorPerformanceChannels();
  channels.push_back({"lambda_i", "-", "mean induced inflow ratio, positive down through the disk (0 for NO_INFLOW)"});
  for (std::size_t k = 0; k < kSampleTags.size(); ++k) {
    const std::string tag = kSampleTags[k];
    const std::string where = fmt::format("first surface, station nearest r/R = {:.2f}", kSampleRadii[k]);
    channels.push_back({"alpha_" + tag, "deg", "effective angle of attack used in the table lookup, " + where});
    channels.push_back({"mach_" + tag, "-", "section Mach number, " + where});
    channels.push_back({"cl_" + tag, "-", "lift coefficient from the table, " + where});
    channels.push_back({"cd_" + tag, "-", "drag coefficient from the table, " + where});
    channels.push_back({"lambda_" + tag, "-",
                        "inflow ratio (free stream + induced) down through the disk over Omega R, " + where});
  }
  return channels;
}

std::unique_ptr<runtime::Server> makeStripAero(const casefile::Case& c, const casefile::Participant& p) {
  return std::make_unique<StripServer>(c, p);  // a throw becomes FAILED at INITIALIZE (runtime)
}

}  // namespace swashplate::adapters
