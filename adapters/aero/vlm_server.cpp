#include "adapters/aero/vlm_server.hpp"

#include "adapters/aero/case_aero_inputs.hpp"

#include "case.pb.h"
#include "hub/protocol/layout.hpp"
#include "solvers/aero/strip/airfoil_table.hpp"
#include "solvers/aero/strip/rotor.hpp"
#include "solvers/aero/vlm/tree_evaluator.hpp"
#include "solvers/aero/vlm/uvlm_solver.hpp"
#include "solvers/aero/vlm/vtk_output.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace swashplate::adapters {

namespace {

namespace kin = protocol::kinematics;
namespace lds = protocol::loads;
using Eigen::Vector3d;

constexpr double kDeg = std::numbers::pi / 180.0;
// Same sample radii and tags as the strip server, so the two servers' channels line up.

Vector3d vec(const casefile::Vec3& v) { return {v.x(), v.y(), v.z()}; }

class VlmServer final : public runtime::Server {
 public:
  VlmServer(const casefile::Case& c, const casefile::Participant& p)
      : name_(p.name()), airfoils_(c, fmt::format("participant '{}' (model vlm)", p.name())), gust_(c.flight()) {
    const casefile::VlmAero& cfg = p.vlm_aero();
    if (cfg.chordwise_panels() < 1)
      fail(fmt::format("vlm_aero.chordwise_panels must be >= 1 (panels per chord), found {}", cfg.chordwise_panels()));
    if (!casefile::VlmWake_IsValid(cfg.wake()) || !casefile::VlmConvection_IsValid(cfg.convection()) ||
        !casefile::VlmCore_IsValid(cfg.core_model()))
      fail("vlm_aero.wake, convection or core_model has an unknown enum value");
    if (!(cfg.radius() > 0.0)) fail(fmt::format("vlm_aero.radius must be > 0 m, found {}", cfg.radius()));
    // CT, CQ and power are scaled by the tip speed, so the speed is needed.
    if (!(cfg.rotor_speed() > 0.0))
      fail(fmt::format("vlm_aero.rotor_speed must be > 0 rad/s (about +rotor_axis), found {}", cfg.rotor_speed()));
    for (const auto& [field, value] : {std::pair{"wake_core_fraction", cfg.wake_core_fraction()},
                                       std::pair{"bound_core_fraction", cfg.bound_core_fraction()},
                                       std::pair{"core_growth_delta", cfg.core_growth_delta()},
                                       std::pair{"max_wake_age", cfg.max_wake_age()}})
      if (!(value >= 0.0)) fail(fmt::format("vlm_aero.{} must be >= 0 (0: default), found {}", field, value));
    if (cfg.max_wake_rows() == 1)
      fail("vlm_aero.max_wake_rows must be 0 (no limit) or >= 2: a wake ring needs two node rows, found 1");
    if (!cfg.tree() && (cfg.tree_theta() != 0.0 || cfg.tree_check_samples() != 0))
      fail("vlm_aero.tree_theta and tree_check_samples apply to the tree code only: set vlm_aero.tree: true");
    const bool wake_length = cfg.max_wake_rows() > 0 || cfg.max_wake_age() > 0;
    if (!(cfg.far_wake_revolutions() >= 0.0 && cfg.far_wake_revolutions() <= 1e4))
      fail(fmt::format("vlm_aero.far_wake_revolutions must be in [0, 1e4] (0: no far wake), found {}",
                       cfg.far_wake_revolutions()));
    if ((cfg.far_wake_revolutions() > 0.0 || cfg.prescribed_start()) && !wake_length)
      fail("vlm_aero.far_wake_revolutions and prescribed_start continue a wake of set length: set "
           "vlm_aero.max_wake_rows or max_wake_age");
    if (cfg.prescribed_start() && cfg.wake() == casefile::VLM_PRESCRIBED_WAKE)
      fail("vlm_aero.prescribed_start applies to VLM_FREE_WAKE only (the wake is prescribed throughout)");
    if (cfg.tree() && !(cfg.tree_theta() >= 0.0 && cfg.tree_theta() < 1.0))
      fail(fmt::format("vlm_aero.tree_theta must be in [0, 1) (0: default 0.27), found {}", cfg.tree_theta()));

    const casefile::FlightCondition& flight = c.flight();
    vlm::SolverOptions options;
    options.density = flight.density() > 0 ? flight.density() : 1.225;
    options.speed_of_sound = flight.speed_of_sound() > 0 ? flight.speed_of_sound() : 340.3;
    options.kinematic_viscosity = (flight.viscosity() > 0 ? flight.viscosity() : 1.81e-5) / options.density;
    options.core_model = cfg.core_model() == casefile::VLM_LAMB_OSEEN ? vlm::CoreModel::kLambOseen
                                                                       : vlm::CoreModel::kVatistas;
    if (cfg.wake_core_fraction() > 0) options.wake_core_fraction = cfg.wake_core_fraction();
    if (cfg.bound_core_fraction() > 0) options.bound_core_fraction = cfg.bound_core_fraction();
    if (cfg.core_growth_delta() > 0) options.core_growth_delta = cfg.core_growth_delta();
    if (cfg.max_wake_age() > 0) options.max_wake_age = cfg.max_wake_age();
    if (cfg.max_wake_rows() > 0) options.max_wake_rows = static_cast<int>(cfg.max_wake_rows());
    options.threads = static_cast<int>(cfg.threads());
    if (cfg.vtk_interval() > 0) {
      vtk_interval_ = cfg.vtk_interval();
      vtk_directory_ = cfg.vtk_directory().empty()
                           ? std::filesystem::path(c.output().directory()) / "vtk" / p.name()
                           : std::filesystem::path(cfg.vtk_directory());
    }
    options.prescribed_inflow = vec(cfg.prescribed_inflow());
    options.prescribed_start = cfg.prescribed_start();
    if (cfg.wake() == casefile::VLM_PRESCRIBED_WAKE) {
      options.convection = vlm::WakeConvection::kPrescribed;
    } else if (cfg.convection() == casefile::VLM_RUNGE_KUTTA_2) {
      options.convection = vlm::WakeConvection::kRungeKutta2;
    } else if (cfg.convection() == casefile::VLM_EULER) {
      options.convection = vlm::WakeConvection::kEuler;
    } else {
      options.convection = vlm::WakeConvection::kAdamsBashforth2;
    }
    density_ = options.density;
    free_stream_ = vec(flight.free_stream());

    try {
      disk_ = rotorDisk(cfg.rotor_axis(), cfg.azimuth_reference(), cfg.hub_center(), cfg.radius(), cfg.rotor_speed(),
                        "vlm_aero");
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
    if (cfg.far_wake_revolutions() > 0.0) {
      options.far_wake.enabled = true;
      options.far_wake.axis = disk_.axis;
      options.far_wake.centre = disk_.center;
      options.far_wake.rotation_rate = disk_.omega;
      options.far_wake.revolutions = cfg.far_wake_revolutions();
    }

    if (p.surfaces_size() < 1) fail("model vlm needs at least one surface");
    std::vector<vlm::SurfaceDefinition> definitions;
    for (const std::string& surface_name : p.surfaces()) {
      const casefile::Surface* surface = nullptr;
      for (const auto& s : c.surfaces())
        if (s.name() == surface_name) surface = &s;
      if (surface == nullptr) fail(fmt::format("surface '{}' is not defined in the case", surface_name));
      vlm::SurfaceDefinition def;
      def.chordwise_panels = static_cast<int>(cfg.chordwise_panels());
      std::vector<const strip::AirfoilTable*> tables;
      for (int k = 0; k < surface->stations_size(); ++k) {
        const casefile::Station& st = surface->stations(k);
        if (!(st.span_end() > st.span_start()) || !(st.chord() > 0.0))
          fail(fmt::format("surface '{}' station {}: degenerate panel (span {} to {} m, chord {} m): expected "
                           "span_end > span_start and chord > 0",
                           surface_name, k, st.span_start(), st.span_end(), st.chord()));
        def.stations.push_back({st.reference_point().x(), st.span_start(), st.span_end(), st.chord(),
                                st.twist_deg() * kDeg});
        tables.push_back(&airfoils_.table(st.airfoil(), surface_name, k));
      }
      definitions.push_back(std::move(def));
      surface_tables_.push_back(std::move(tables));
      surfaces_.push_back({surface_name, static_cast<std::size_t>(surface->stations_size()), {}});
    }
    assignProfileDrag(definitions);
    solver_ = std::make_unique<vlm::UvlmSolver>(std::move(definitions), options);
    if (cfg.tree()) {
      vlm::TreeOptions tree;
      if (cfg.tree_theta() > 0.0) tree.theta = cfg.tree_theta();
      tree.threads = options.threads;
      tree.check_samples = static_cast<int>(cfg.tree_check_samples());
      // With the check on, every evaluation runs the tree (also below TreeOptions::min_targets,
      // where it would call the direct kernel), so that the logged error is the tree's.
      if (tree.check_samples > 0) tree.min_targets = 0;
      tree_ = std::make_unique<vlm::TreeEvaluator>(tree);
      solver_->setEvaluator(tree_.get());
    }

    // Sample stations: nearest strip mid-span to each r/R on the first surface.
    const casefile::Surface* first = nullptr;
    for (const auto& s : c.surfaces())
      if (s.name() == p.surfaces(0)) first = &s;
    for (const double r : kSampleRadii) {
      int best = 0;
      const auto distance = [&](int j) {
        return std::abs(0.5 * (first->stations(j).span_start() + first->stations(j).span_end()) / disk_.radius - r);
      };
      for (int i = 1; i < first->stations_size(); ++i)
        if (distance(i) < distance(best)) best = i;
      samples_.push_back(static_cast<std::size_t>(best));
    }
  }

  std::string model() const override { return "vlm"; }
  std::vector<protocol::Channel> sensorChannels() const override { return vlmChannels(); }

  void initialize(const runtime::StepInputs& in, runtime::StepOutputs& out) override {
    // The folder is made here, not in the constructor, so that a bad path fails this participant
    // at INITIALIZE with its name, like every other model error.
    if (vtk_interval_ > 0) vtk_ = std::make_unique<vlm::VtkSeriesWriter>(vtk_directory_);
    evaluate(in, 0.0, out);
  }

  // The step is from the kinematics last evaluated to these (the parallel scheme's step 0 sees
  // kinematics(0) again: dt = 0, which the solver cannot shed a wake row over, so it is skipped).
  void advance(const runtime::StepContext&, const runtime::StepInputs& in, runtime::StepOutputs& out) override {
    evaluate(in, in.time - last_time_, out);
  }

 private:
  struct Surface {
    std::string name;
    std::size_t stations = 0;
    std::vector<vlm::StationKinematics> kinematics;
  };

  [[noreturn]] void fail(const std::string& message) const {
    throw std::invalid_argument(fmt::format("participant '{}' (model vlm): {}", name_, message));
  }

  // The solver's profile-drag callback is per surface and has no station index, so a surface must
  // use one airfoil along its span; cd comes from that table along the local relative flow.
  void assignProfileDrag(std::vector<vlm::SurfaceDefinition>& definitions) {
    for (std::size_t s = 0; s < definitions.size(); ++s) {
      const std::vector<const strip::AirfoilTable*>& tables = surface_tables_[s];
      bool uniform = true;
      for (const auto* t : tables) uniform = uniform && t == tables.front();
      if (!uniform)
        fail(fmt::format("surface '{}': model vlm needs one airfoil per surface (the solver's profile-drag callback "
                         "has no station index)",
                         surfaces_[s].name));
      const strip::AirfoilTable* t = tables.front();
      definitions[s].profile_drag = [t](double alpha, double mach) { return t->cd().evaluate(alpha, mach); };
    }
  }



  void decode(const runtime::StepInputs& in) {
    for (Surface& s : surfaces_) {
      const std::vector<double>& data = in.surfaces.at(s.name);
      if (data.size() != s.stations * kin::kStride)
        throw std::runtime_error(fmt::format("kinematics of surface '{}' have {} values, expected {} stations x {}",
                                             s.name, data.size(), s.stations, kin::kStride));
      s.kinematics.resize(s.stations);
      for (std::size_t i = 0; i < s.stations; ++i) {
        const double* d = data.data() + i * kin::kStride;
        // Only position, orientation and the two velocities feed the lattice; a NaN there would
        // poison the whole linear system, so it is named here instead.
        for (std::size_t k = 0; k < kin::kAcceleration; ++k)
          if (!std::isfinite(d[k]))
            throw std::runtime_error(fmt::format("kinematics of surface '{}' station {}: value {} is {}, expected a "
                                                 "finite number",
                                                 s.name, i, k, d[k]));
        vlm::StationKinematics& k = s.kinematics[i];
        k.position = read3(d + kin::kPosition);
        k.orientation = unitOrientation(d + kin::kOrientation, s.name, i);
        k.velocity = read3(d + kin::kVelocity);
        k.angular_velocity = read3(d + kin::kAngularVelocity);
      }
    }
  }

  void evaluate(const runtime::StepInputs& in, double dt, runtime::StepOutputs& out) {
    decode(in);
    std::vector<std::vector<vlm::StationKinematics>> kinematics;
    for (const Surface& s : surfaces_) kinematics.push_back(s.kinematics);
    // dt = 0 after the first step would shed a zero-length wake row (a degenerate ring): keep
    // the loads of the same kinematics instead.
    if (!stepped_ || dt > 0.0) {
      solver_->step(kinematics, free_stream_ + gust_.at(in.time), dt);
      stepped_ = true;
      if (tree_ && tree_->options().check_samples > 0) {
        const vlm::TreeErrorCheck& e = tree_->lastCheck();
        spdlog::info("{}: tree code at level {}: max error {:.3g} of the largest induced speed {:.4g} m/s ({} samples, "
                     "last evaluation of the step)",
                     name_, in.level, e.max_rel_error, e.max_speed, e.samples);
      }
    }
    last_time_ = in.time;
    // Levels only go forward; the parallel scheme's step 0 sees level 0 again and is not rewritten.
    if (vtk_ && in.level % static_cast<int32_t>(vtk_interval_) == 0 && in.level > vtk_last_level_) {
      vtk_->write(in.level, in.time, *solver_);
      vtk_last_level_ = in.level;
    }

    std::vector<Vector3d> positions;
    std::vector<strip::NodeLoad> loads;
    for (std::size_t j = 0; j < surfaces_.size(); ++j) {
      const auto& result = solver_->loads(j);
      std::vector<double> data(result.size() * lds::kStride);
      for (std::size_t i = 0; i < result.size(); ++i) {
        double* d = data.data() + i * lds::kStride;
        for (int a = 0; a < 3; ++a) {
          d[lds::kForce + a] = result[i].force[a];
          d[lds::kMoment + a] = result[i].moment[a];
        }
        positions.push_back(surfaces_[j].kinematics[i].position);
        loads.push_back({result[i].force, result[i].moment});
      }
      out.surfaces[surfaces_[j].name] = std::move(data);
    }
    // Rotor totals through the strip solver's helper, so both servers define CT and CQ alike.
    const strip::RotorPerformance p = strip::rotorPerformance(positions, loads, disk_, density_);
    out.sensors = {p.thrust, p.torque, p.power, p.ct, p.cq};
    const auto& first = solver_->loads(0);
    for (const std::size_t k : samples_) {
      out.sensors.push_back(first[k].alpha / kDeg);  // FRAMES.md sign
      out.sensors.push_back(first[k].circulation);
    }
  }

  std::string name_;
  CaseAirfoils airfoils_;  // stable table addresses for the solver
  Gust gust_;
  double density_ = 1.225;         // kg/m^3
  strip::RotorDisk disk_;
  Vector3d free_stream_ = Vector3d::Zero();
  std::vector<std::vector<const strip::AirfoilTable*>> surface_tables_;
  std::vector<Surface> surfaces_;
  std::unique_ptr<vlm::TreeEvaluator> tree_;  // declared before solver_: it must outlive the solver
  std::unique_ptr<vlm::UvlmSolver> solver_;
  std::vector<std::size_t> samples_;
  bool stepped_ = false;
  uint32_t vtk_interval_ = 0;  // time levels between VTK files; 0: none
  std::filesystem::path vtk_directory_;
  std::unique_ptr<vlm::VtkSeriesWriter> vtk_;
  int32_t vtk_last_level_ = -1;
  double last_time_ = 0.0;  // s
};

}  // namespace

std::vector<protocol::Channel> vlmChannels() {
  std::vector<protocol::Channel> channels = rotorPerformanceChannels();
  for (std::size_t k = 0; k < kSampleTags.size(); ++k) {
    const std::string tag = kSampleTags[k];
    const std::string where = fmt::format("first surface, station nearest r/R = {:.2f}", kSampleRadii[k]);
    channels.push_back({"alpha_" + tag, "deg", "angle of attack of the relative flow at the bound vortices, " + where});
    channels.push_back({"gamma_" + tag, "m^2/s", "bound circulation of the lattice column, " + where});
  }
  return channels;
}

std::unique_ptr<runtime::Server> makeVlmAero(const casefile::Case& c, const casefile::Participant& p) {
  return std::make_unique<VlmServer>(c, p);  // a throw becomes FAILED at INITIALIZE (runtime)
}

}  // namespace swashplate::adapters
