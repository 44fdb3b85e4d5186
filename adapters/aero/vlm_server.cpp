#include "adapters/aero/vlm_server.hpp"

#include "adapters/aero/case_aero_inputs.hpp"
#include "adapters/state_file.hpp"

#include "case.pb.h"
#include "hub/protocol/layout.hpp"
#include "solvers/aero/strip/airfoil_table.hpp"
#include "solvers/aero/strip/rotor.hpp"
#include "solvers/state/state_blob.hpp"
#include "solvers/aero/vlm/hover_relaxation.hpp"
#include "solvers/aero/vlm/rotor_wake_defaults.hpp"
#include "solvers/aero/vlm/tree_evaluator.hpp"
#include "solvers/aero/vlm/uvlm_solver.hpp"
#include "solvers/aero/vlm/vtk_output.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace swashplate::adapters {

namespace {

namespace kin = protocol::kinematics;
namespace lds = protocol::loads;
using Eigen::Vector3d;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kRelaxedStartWakeCoreFraction = 1.0;  // -, wake_core_fraction's default with relaxed_start
// Same sample radii and tags as the strip server, so the two servers' channels line up.

Vector3d vec(const casefile::Vec3& v) { return {v.x(), v.y(), v.z()}; }

// Checkpoint file of one vlm participant: <directory>/<name>.vlm-state, a state::StateBlob (the
// shared versioned format: exact IEEE-754 bit patterns, errors naming byte and field) of this kind
// and version. Bump the version whenever the fields written below change.
constexpr std::string_view kStateKind = "vlm-aero-server";
constexpr std::uint32_t kStateVersion = 1;

void writeDoubles(state::StateBlobWriter& out, const std::vector<double>& v) {
  out.u64(v.size());
  for (const double x : v) out.f64(x);
}

// A list of doubles whose length the model fixes (`expected`), or, with expected = -1, any length
// that fits in the blob (`limit` values: a corrupt count must not allocate beyond the file).
std::vector<double> readDoubles(state::StateBlobReader& in, std::string_view field, std::uint64_t expected,
                                std::uint64_t limit) {
  const std::string count_field = std::string(field) + " count";
  const std::uint64_t n = expected == static_cast<std::uint64_t>(-1) ? in.u64(count_field) : in.count(count_field, expected);
  if (n > limit)
    throw state::StateBlobError(fmt::format("field '{}': count {} exceeds what the blob can hold ({} values)", field,
                                            n, limit));
  std::vector<double> v(n);
  for (double& x : v) x = in.f64(field);
  return v;
}

void writeKinematics(state::StateBlobWriter& out, const vlm::StationKinematics& k) {
  for (int a = 0; a < 3; ++a) out.f64(k.position[a]);
  out.f64(k.orientation.w());
  out.f64(k.orientation.x());
  out.f64(k.orientation.y());
  out.f64(k.orientation.z());
  for (int a = 0; a < 3; ++a) out.f64(k.velocity[a]);
  for (int a = 0; a < 3; ++a) out.f64(k.angular_velocity[a]);
}

vlm::StationKinematics readKinematics(state::StateBlobReader& in) {
  vlm::StationKinematics k;
  for (int a = 0; a < 3; ++a) k.position[a] = in.f64("factored kinematics position");
  k.orientation.w() = in.f64("factored kinematics orientation w");
  k.orientation.x() = in.f64("factored kinematics orientation x");
  k.orientation.y() = in.f64("factored kinematics orientation y");
  k.orientation.z() = in.f64("factored kinematics orientation z");
  for (int a = 0; a < 3; ++a) k.velocity[a] = in.f64("factored kinematics velocity");
  for (int a = 0; a < 3; ++a) k.angular_velocity[a] = in.f64("factored kinematics angular velocity");
  return k;
}

// The whole vlm::SolverState: per surface the wake (node rows, nodes, ring circulations, ages,
// core radii, the last two node velocities = the Adams-Bashforth 2 history, the truncation flag:
// the far wake attaches to a truncated wake), the bound circulation (the surface state), then the
// step count, time, last dt and the kinematics of the factored lattice. The helical far wake is
// built from these each evaluation, so it needs nothing of its own.
void writeSolverState(state::StateBlobWriter& out, const vlm::SolverState& s) {
  out.u64(s.wakes.size());
  for (std::size_t k = 0; k < s.wakes.size(); ++k) {
    const vlm::WakeState& w = s.wakes[k];
    out.u64(static_cast<std::uint64_t>(w.rows));
    writeDoubles(out, w.nodes);
    writeDoubles(out, w.gamma);
    writeDoubles(out, w.age);
    writeDoubles(out, w.core0);
    writeDoubles(out, w.velocity);
    writeDoubles(out, w.velocity_prev);
    out.flag(w.truncated);
    writeDoubles(out, s.bound_gamma[k]);
  }
  out.u64(static_cast<std::uint64_t>(s.steps));
  out.f64(s.time);
  out.f64(s.last_dt);
  out.u64(s.factored_kinematics.size());
  for (const auto& surface : s.factored_kinematics) {
    out.u64(surface.size());
    for (const auto& k : surface) writeKinematics(out, k);
  }
}

// `stations` and `panels` per surface of the model restoring; `limit` bounds any count (values
// the blob can hold). Sizes are checked here against the model, and again by restoreState.
vlm::SolverState readSolverState(state::StateBlobReader& in, const std::vector<std::size_t>& stations,
                                 const std::vector<std::size_t>& panels, std::uint64_t limit) {
  vlm::SolverState s;
  const std::size_t surfaces = in.count("surface count", stations.size());
  s.wakes.resize(surfaces);
  s.bound_gamma.resize(surfaces);
  constexpr auto any = static_cast<std::uint64_t>(-1);
  for (std::size_t k = 0; k < surfaces; ++k) {
    vlm::WakeState& w = s.wakes[k];
    const std::uint64_t rows = in.u64("wake rows");
    if (rows > limit) throw state::StateBlobError(fmt::format("field 'wake rows': {} exceeds the blob", rows));
    w.rows = static_cast<int>(rows);
    const std::uint64_t nodes = 3 * rows * (stations[k] + 1);
    const std::uint64_t rings = (rows > 0 ? rows - 1 : 0) * stations[k];
    w.nodes = readDoubles(in, "wake nodes", nodes, limit);
    w.gamma = readDoubles(in, "wake circulation", rings, limit);
    w.age = readDoubles(in, "wake age", rows, limit);
    w.core0 = readDoubles(in, "wake core radius", rows > 0 ? stations[k] : any, limit);
    w.velocity = readDoubles(in, "wake velocity", nodes, limit);
    w.velocity_prev = readDoubles(in, "wake previous velocity", nodes, limit);
    w.truncated = in.flag("wake truncated");
    s.bound_gamma[k] = readDoubles(in, "bound circulation", panels[k], limit);
  }
  s.steps = static_cast<int>(in.u64("steps"));
  s.time = in.f64("time");
  s.last_dt = in.f64("last dt");
  const std::uint64_t factored = in.u64("factored kinematics surface count");
  if (factored != 0 && factored != surfaces)
    throw state::StateBlobError(fmt::format("field 'factored kinematics surface count': {}, expected 0 or {}",
                                            factored, surfaces));
  s.factored_kinematics.resize(factored);
  for (std::size_t k = 0; k < factored; ++k) {
    const std::uint64_t n = in.count("factored kinematics station count", stations[k]);
    for (std::uint64_t i = 0; i < n; ++i) s.factored_kinematics[k].push_back(readKinematics(in));
  }
  return s;
}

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
    if (!(cfg.default_wake_diameters() >= 0.0 && cfg.default_wake_diameters() <= 1e3))
      fail(fmt::format("vlm_aero.default_wake_diameters must be in [0, 1e3] rotor diameters (0: 4), found {}",
                       cfg.default_wake_diameters()));
    // No wake length in the case: it follows the rotor (rotor_wake_defaults.hpp).
    const bool default_wake =
        cfg.max_wake_rows() == 0 && cfg.max_wake_age() == 0.0 && cfg.far_wake_revolutions() == 0.0;
    if (!default_wake && cfg.default_wake_diameters() != 0.0)
      fail("vlm_aero.default_wake_diameters applies to the default wake only: leave max_wake_rows, max_wake_age and "
           "far_wake_revolutions at 0");
    const bool wake_length = cfg.max_wake_rows() > 0 || cfg.max_wake_age() > 0 || default_wake;
    if (!(cfg.far_wake_revolutions() >= 0.0 && cfg.far_wake_revolutions() <= 1e4))
      fail(fmt::format("vlm_aero.far_wake_revolutions must be in [0, 1e4] (0: no far wake), found {}",
                       cfg.far_wake_revolutions()));
    if ((cfg.far_wake_revolutions() > 0.0 || cfg.prescribed_start()) && !wake_length)
      fail("vlm_aero.far_wake_revolutions and prescribed_start continue a wake of set length: set "
           "vlm_aero.max_wake_rows or max_wake_age");
    if (cfg.prescribed_start() && cfg.wake() == casefile::VLM_PRESCRIBED_WAKE)
      fail("vlm_aero.prescribed_start applies to VLM_FREE_WAKE only (the wake is prescribed throughout)");
    if (cfg.relaxed_start()) {
      if (cfg.wake() == casefile::VLM_PRESCRIBED_WAKE || cfg.prescribed_start())
        fail("vlm_aero.relaxed_start applies to VLM_FREE_WAKE without prescribed_start");
      if (cfg.max_wake_rows() < 2 && !default_wake)
        fail(fmt::format("vlm_aero.relaxed_start needs vlm_aero.max_wake_rows >= 2 (the relaxed wake's rows), found {}",
                         cfg.max_wake_rows()));
      if (!(c.time().dt() > 0.0))
        fail(fmt::format("vlm_aero.relaxed_start needs time.dt > 0 s (the rows' spacing), found {}", c.time().dt()));
    } else if (cfg.relaxed_start_iterations() != 0) {
      fail("vlm_aero.relaxed_start_iterations applies to relaxed_start only: set vlm_aero.relaxed_start: true");
    }
    if (cfg.tree() && !(cfg.tree_theta() >= 0.0 && cfg.tree_theta() < 1.0))
      fail(fmt::format("vlm_aero.tree_theta must be in [0, 1) (0: default 0.27), found {}", cfg.tree_theta()));

    const casefile::FlightCondition& flight = c.flight();
    vlm::SolverOptions options;
    options.density = flight.density() > 0 ? flight.density() : 1.225;
    options.speed_of_sound = flight.speed_of_sound() > 0 ? flight.speed_of_sound() : 340.3;
    options.kinematic_viscosity = (flight.viscosity() > 0 ? flight.viscosity() : 1.81e-5) / options.density;
    options.core_model = cfg.core_model() == casefile::VLM_LAMB_OSEEN ? vlm::CoreModel::kLambOseen
                                                                       : vlm::CoreModel::kVatistas;
    if (cfg.wake_core_fraction() > 0) {
      options.wake_core_fraction = cfg.wake_core_fraction();
    } else if (cfg.relaxed_start()) {
      // The periodic wake's young tip vortex passes just under the next blade and has had no time
      // to grow a core: with the time-marching default (0.25) the relaxation diverges (node change
      // 1.5 R after 150 iterations on cases/vlm_hover_free_wake.case, 2 free revolutions), with 0.5
      // it stalls at 0.056 R; one element converges in 96 iterations (solvers/aero/vlm/README.md).
      options.wake_core_fraction = kRelaxedStartWakeCoreFraction;
    }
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
    if (default_wake) {
      if (!(c.time().dt() > 0.0))
        fail(fmt::format("vlm_aero: the default wake length (no max_wake_rows, max_wake_age or far_wake_revolutions "
                         "set) needs time.dt > 0 s, found {}",
                         c.time().dt()));
      vlm::RotorWakeInput in;
      in.radius = cfg.radius();
      in.rotation_rate = disk_.omega;
      in.dt = c.time().dt();
      in.axis = disk_.axis;
      in.free_stream = free_stream_;
      if (cfg.default_wake_diameters() > 0.0) in.diameters = cfg.default_wake_diameters();
      const vlm::RotorWakeLength d = vlm::defaultRotorWake(in);
      if (d.axial) {
        options.max_wake_rows = d.max_wake_rows;
        options.far_wake.revolutions = d.far_wake_revolutions;
        options.far_wake.min_depth = d.far_wake_min_depth;
        options.far_wake.max_revolutions = d.far_wake_max_revolutions;
        options.far_wake.downstream_only = true;
      } else {
        if (cfg.relaxed_start())
          fail(fmt::format("vlm_aero.relaxed_start applies to hover and axial flight, and the default wake found "
                           "edgewise flight (mu {:.3g}): set vlm_aero.max_wake_rows",
                           d.advance_ratio));
        options.max_wake_age = d.max_wake_age;
      }
      default_wake_ = d;
      spdlog::info("{}: {}", name_, d.description);
    }
    if (cfg.relaxed_start()) {
      relaxation_ = std::make_unique<vlm::HoverRelaxationOptions>();
      relaxation_->axis = disk_.axis;
      relaxation_->centre = disk_.center;
      relaxation_->rotation_rate = disk_.omega;
      relaxation_->step_azimuth = disk_.omega * c.time().dt();
      relaxation_->rows = options.max_wake_rows + 1;
      relaxation_->relaxation = 0.2;
      relaxation_->tolerance = 2e-3;
      relaxation_->max_iterations =
          cfg.relaxed_start_iterations() > 0 ? static_cast<int>(cfg.relaxed_start_iterations()) : 150;
      relaxation_->start_inflow = options.prescribed_inflow;
      relaxation_->free_stream = free_stream_;
      if (!(relaxation_->step_azimuth > 0.0 && relaxation_->step_azimuth < 1.0))
        fail(fmt::format("vlm_aero.relaxed_start: rotor_speed * time.dt = {} rad between wake rows, expected in (0, 1)",
                         relaxation_->step_azimuth));
    }
    if (cfg.far_wake_revolutions() > 0.0 || (default_wake_ && default_wake_->axial)) {
      options.far_wake.enabled = true;
      options.far_wake.axis = disk_.axis;
      options.far_wake.centre = disk_.center;
      options.far_wake.rotation_rate = disk_.omega;
      if (!default_wake_) options.far_wake.revolutions = cfg.far_wake_revolutions();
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

  // At a step boundary: the solver's whole state (writeSolverState) and the server's own (the
  // time last evaluated, whether it has stepped, the last VTK level). The orchestrator does not
  // send CHECKPOINT/RESTORE commands yet; the runtime hooks and this file are ready for it.
  void checkpoint(const std::filesystem::path& directory) override {
    state::StateBlobWriter out(kStateKind, kStateVersion);
    writeSolverState(out, solver_->saveState());
    out.flag(stepped_);
    out.f64(last_time_);
    out.u64(static_cast<std::uint64_t>(static_cast<std::int64_t>(vtk_last_level_)));
    writeStateFile(statePath(directory), out.bytes(), name_);
  }

  // Reads everything before changing anything: a refused file leaves the server as it was.
  void restore(const std::filesystem::path& directory) override {
    const std::filesystem::path file = statePath(directory);
    const std::vector<std::uint8_t> bytes = readStateFile(file, name_);
    state::StateBlobReader in(bytes, kStateKind, kStateVersion, file.string());
    std::vector<std::size_t> stations, panels;
    for (std::size_t k = 0; k < solver_->surfaceCount(); ++k) {
      stations.push_back(surfaces_[k].stations);
      panels.push_back(solver_->boundCirculation(k).size());
    }
    vlm::SolverState state;
    bool stepped = false;
    double last_time = 0.0;
    std::int64_t vtk_level = -1;
    try {
      state = readSolverState(in, stations, panels, bytes.size() / 8);
      stepped = in.flag("stepped");
      last_time = in.f64("last time");
      vtk_level = static_cast<std::int64_t>(in.u64("last vtk level"));
      in.finish();
    } catch (const state::StateBlobError& e) {
      // The reader names the file and byte; the count checks above name only the field.
      const std::string what = e.what();
      if (what.find(file.string()) != std::string::npos) throw;
      throw state::StateBlobError(fmt::format("{}: {}", file.string(), what));
    }
    try {
      solver_->restoreState(state);
    } catch (const std::invalid_argument& e) {
      throw state::StateBlobError(fmt::format("{}: {}", file.string(), e.what()));
    }
    stepped_ = stepped;
    last_time_ = last_time;
    vtk_last_level_ = static_cast<int32_t>(vtk_level);
  }

 private:
  struct Surface {
    std::string name;
    std::size_t stations = 0;
    std::vector<vlm::StationKinematics> kinematics;
  };

  std::filesystem::path statePath(const std::filesystem::path& directory) const {
    return directory / (name_ + ".vlm-state");
  }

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

  // Once, when the default wake's far wake first attaches: how long it came out, and a warning when
  // its turn cap kept it short of the default length (a rotor at almost no thrust hardly drifts).
  void reportDefaultFarWake(int32_t level) {
    const vlm::UvlmSolver::FarWakeExtent e = solver_->farWakeExtent(0);
    if (e.revolutions == 0.0) return;  // not attached yet
    far_wake_reported_ = true;
    if (e.depth + 1e-9 * default_wake_->far_wake_min_depth < default_wake_->far_wake_min_depth)
      spdlog::warn("{}: the default far wake attached at level {} reaches only {:.4g} m below the disk with its "
                   "{:.0f} turns, short of {:.4g} m (the wake drifts {:.3g} m/s): set vlm_aero.max_wake_rows and "
                   "far_wake_revolutions",
                   name_, level, e.depth, e.revolutions, default_wake_->far_wake_min_depth, solver_->farWakeDrift());
    else
      spdlog::info("{}: the default far wake attached at level {}: {:.1f} turns, its end {:.4g} m below the disk "
                   "(drift {:.3g} m/s)",
                   name_, level, e.revolutions, e.depth, solver_->farWakeDrift());
  }

  void evaluate(const runtime::StepInputs& in, double dt, runtime::StepOutputs& out) {
    decode(in);
    std::vector<std::vector<vlm::StationKinematics>> kinematics;
    for (const Surface& s : surfaces_) kinematics.push_back(s.kinematics);
    // dt = 0 after the first step would shed a zero-length wake row (a degenerate ring): keep
    // the loads of the same kinematics instead.
    if (!stepped_ || dt > 0.0) {
      solver_->step(kinematics, free_stream_ + gust_.at(in.time), dt);
      if (!stepped_ && relaxation_) {
        // The first evaluation: replace the start-up wake by the relaxed periodic free wake.
        relaxation_->free_stream = free_stream_ + gust_.at(in.time);
        const vlm::HoverRelaxationResult r = vlm::relaxHoverWake(*solver_, kinematics, *relaxation_);
        if (r.converged)
          spdlog::info("{}: relaxed start converged in {} iterations (node change {:.2g} R)", name_, r.iterations,
                       r.change.back());
        else
          spdlog::warn("{}: relaxed start NOT converged after {} iterations (node change {:.2g} R, wanted {:.2g})",
                       name_, r.iterations, r.change.back(), relaxation_->tolerance);
      }
      stepped_ = true;
      if (default_wake_ && default_wake_->axial && !far_wake_reported_) reportDefaultFarWake(in.level);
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
  std::unique_ptr<vlm::HoverRelaxationOptions> relaxation_;  // relaxed_start only
  std::optional<vlm::RotorWakeLength> default_wake_;  // the case set no wake length
  bool far_wake_reported_ = false;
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
