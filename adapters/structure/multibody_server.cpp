#include "adapters/structure/multibody_server.hpp"

#include "adapters/structure/markers.hpp"
#include "adapters/state_file.hpp"
#include "adapters/structure/multibody_model.hpp"
#include "case.pb.h"
#include "hub/protocol/layout.hpp"
#include "solvers/state/state_blob.hpp"
#include "solvers/structure/dynamic_solver.hpp"
#include "solvers/structure/static_solver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <limits>
#include <optional>
#include <stdexcept>

namespace swashplate::adapters {

namespace {

namespace cf = casefile;
namespace kin = protocol::kinematics;
namespace ld = protocol::loads;
using structure::Mat3;
using structure::Vec3;
using structure::Vec6;

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

Vec3 vec(const cf::Vec3& v) { return {v.x(), v.y(), v.z()}; }

// The unit of a sensor's channel; joint coordinates by their joint's type (the sensor passed
// checkMultibody, so its joint exists).
std::string unitOf(const cf::Multibody& config, const cf::MbSensor& s) {
  using K = cf::MbSensor;
  const auto angle = [&] {
    for (const auto& j : config.joints())
      if (j.name() == s.target())
        return structure::joints::coordinateIsAngle(jointType(j.type()), static_cast<int>(s.coordinate()));
    return true;
  };
  switch (s.kind()) {
    case K::NODE_POSITION: return "m";
    case K::NODE_VELOCITY: return "m/s";
    case K::NODE_ROTATION:
    case K::JOINT_ANGLE: return "rad";
    case K::NODE_ANGULAR_VELOCITY:
    case K::JOINT_RATE: return "rad/s";
    case K::JOINT_FORCE:
    case K::BEAM_FORCE: return "N";
    case K::JOINT_COORDINATE: return angle() ? "rad" : "m";
    case K::JOINT_COORDINATE_RATE: return angle() ? "rad/s" : "m/s";
    case K::JOINT_DRIVE_FORCE: return angle() ? "N m" : "N";
    default: return "N m";
  }
}

// Checkpoint file of one multibody participant: <directory>/<name>.multibody-state, a state blob
// (solvers/state/state_blob.hpp: exact IEEE-754 bit patterns, errors naming byte and field) of
// this kind and version; bump the version whenever the fields written by checkpoint() change.
constexpr std::string_view kStateKind = "multibody-structure-server";
constexpr std::uint32_t kStateVersion = 1;

// Fixed-size Eigen vectors and matrices (and node states) as counted lists of doubles.
template <class T>
void writeList(state::StateBlobWriter& out, const std::vector<T>& values) {
  out.u64(values.size());
  for (const T& v : values)
    for (Eigen::Index i = 0; i < v.size(); ++i) out.f64(v.data()[i]);
}
template <class T>
void readList(state::StateBlobReader& in, std::string_view field, std::vector<T>& values, std::size_t expected) {
  in.count(std::string(field) + " count", expected);
  values.resize(expected);
  for (T& v : values)
    for (Eigen::Index i = 0; i < v.size(); ++i) v.data()[i] = in.f64(field);
}

class MultibodyServer final : public runtime::Server {
 public:
  MultibodyServer(const cf::Case& c, const cf::Participant& p) : name_(p.name()), config_(p.multibody()) {
    const std::vector<std::string> surfaces(p.surfaces().begin(), p.surfaces().end());
    if (auto problems = checkMultibody(config_, surfaces); !problems.empty()) {
      std::string text;
      for (const auto& pr : problems) text += fmt::format("\n  participants[{}].{}: {}", index(c, p), pr.field, pr.message);
      fail(fmt::format("invalid model:{}", text));
    }
    built_ = buildMultibody(config_);
    structure::StructuralModel& m = *built_.model;
    bindMarkers(c, p);

    const double t0 = c.time().start();
    m.setTime(t0);
    const cf::MbInitialRotation& rot = config_.initial_rotation();
    double static_scale = 0.0;
    if (rot.steady_equilibrium()) static_scale = steadyEquilibrium(rot.speed() * vec(rot.axis()).normalized());
    if (rot.speed() != 0.0) {
      const Vec3 w = rot.speed() * vec(rot.axis()).normalized();
      const Vec3 center = vec(rot.center());
      for (int n = 0; n < m.nodeCount(); ++n) {
        const Vec3 r = m.state()[static_cast<std::size_t>(n)].position - center;
        m.velocities()[static_cast<std::size_t>(n)] << w.cross(r), w;
        m.accelerations()[static_cast<std::size_t>(n)] << w.cross(w.cross(r)), Vec3::Zero();
      }
    }
    const cf::MbSolver& s = config_.solver();
    substeps_ = s.substeps() == 0 ? 1 : static_cast<int>(s.substeps());
    structure::DynamicSolverOptions options;
    options.rhoInf = s.rho_inf() == 0.0 ? 0.6 : s.rho_inf();
    options.scheme = s.integrator() == cf::MbSolver::ENERGY_PRESERVING ? structure::DynamicScheme::EnergyPreserving
                     : s.integrator() == cf::MbSolver::ENERGY_DECAYING ? structure::DynamicScheme::EnergyDecaying
                                                                       : structure::DynamicScheme::GeneralizedAlpha;
    options.timeStep = c.time().dt() / substeps_;
    options_dt_ = options.timeStep;
    options.residualTolerance = s.residual_tolerance() == 0.0 ? 1e-8 : s.residual_tolerance();
    options.incrementTolerance = s.increment_tolerance() == 0.0 ? 1e-8 : s.increment_tolerance();
    options.constraintTolerance = s.constraint_tolerance() == 0.0 ? 1e-10 : s.constraint_tolerance();
    options.maxIterations = s.max_iterations() == 0 ? 20 : static_cast<int>(s.max_iterations());
    options.modifiedNewton = s.modified_newton();
    if (!s.corotation_node().empty()) options.corotationNode = built_.nodes.at(s.corotation_node());
    if (s.extrapolated_predictor()) options.predictor = structure::DynamicPredictor::Extrapolated;
    options.corotateNodes = s.corotate_nodes();
    solver_ = std::make_unique<structure::DynamicSolver>(m, options);
    // The dynamic solver picks its own constraint scale; the physical reactions s lambda of the
    // equilibrium must not change with it.
    if (static_scale > 0.0) m.multipliers() *= static_scale / m.constraintScale();
  }

  std::string model() const override { return "multibody"; }
  std::vector<protocol::Channel> sensorChannels() const override { return channels_; }

  void connect(const runtime::Directories&, const runtime::Directories& actuators) override {
    for (auto& j : built_.joints)
      for (auto& a : j.actuated) joint_inputs_.push_back({&a, resolve(actuators, a.actuator)});
    for (const auto& t : built_.torques) torque_inputs_.push_back({&t, resolve(actuators, t.actuator)});
    for (const auto& f : built_.joint_forces) force_inputs_.push_back({&f, resolve(actuators, f.actuator)});
  }

  void initialize(const runtime::StepInputs&, runtime::StepOutputs& out) override { write(out); }

  void advance(const runtime::StepContext& ctx, const runtime::StepInputs& in, runtime::StepOutputs& out) override {
    structure::StructuralModel& m = *built_.model;
    const auto t0 = Clock::now();
    applyLoads(in);
    for (auto& [coordinate, input] : joint_inputs_) {
      ActuatedAngle& ramp = *coordinate->ramp;
      ramp = ramp.next(ctx.time, ctx.dt, coordinate->scale * value(in, input) + coordinate->offset);
    }
    for (const auto& [force, input] : force_inputs_)
      m.setJointSpringForce(force->element, force->scale * value(in, input) + force->offset);
    const auto t1 = Clock::now();
    iterations_ = 0;
    for (int k = 0; k < substeps_; ++k) {
      const structure::DynamicStepReport rep = solver_->step();
      iterations_ += rep.iterations;
      if (!rep.converged)
        fail(fmt::format("time integration failed in coupling step {} (t = {} s -> {} s), substep {} of {}: {}",
                         ctx.tag.step, ctx.time, ctx.time + ctx.dt, k + 1, substeps_, rep.failure));
    }
    // Substeps of the case's dt / substeps add up to the coupling clock's t_n+1 up to round-off,
    // which would accumulate over a long run: re-align (a real mismatch is a bug, not round-off).
    if (std::abs(m.time() - (ctx.time + ctx.dt)) > 1e-6 * ctx.dt)
      fail(fmt::format("internal time {} s does not reach t_n+1 = {} s (the case's dt is {} s)", m.time(),
                       ctx.time + ctx.dt, options_dt_ * substeps_));
    m.setTime(ctx.time + ctx.dt);
    const auto t2 = Clock::now();
    writeMarkers(out);
    const auto t3 = Clock::now();
    writeSensors(out);
    const auto t4 = Clock::now();
    profile_.steps += 1;
    profile_.iterations += iterations_;
    profile_.loadSeconds += seconds(t0, t1);
    profile_.solveSeconds += seconds(t1, t2);
    profile_.markerSeconds += seconds(t2, t3);
    profile_.sensorSeconds += seconds(t3, t4);
    profile_.solver = solver_->stats();
  }

  const MultibodyProfile& profile() const { return profile_; }

  // At a step boundary: the model's carried state (nodal positions, rotations, velocities,
  // accelerations, multipliers, time, constraint scale, unwrapped joint coordinates, joint-spring
  // forces), the integrator's (generalized-alpha pseudo-accelerations, round-off floor) and the
  // actuated coordinates' ramps. The kept factorization is not written: checkpoint and restore both
  // discard it (DynamicSolver::CarriedState), so this server and a restored one continue bit for bit.
  // The loads of a step come from its inputs and are not state.
  void checkpoint(const std::filesystem::path& directory) override {
    const structure::StructuralModel::CarriedState c = built_.model->carriedState();
    const structure::DynamicSolver::CarriedState d = solver_->carriedState();
    state::StateBlobWriter out(kStateKind, kStateVersion);
    out.u64(c.state.size());
    for (const structure::NodeState& n : c.state) {
      for (Eigen::Index i = 0; i < 3; ++i) out.f64(n.position(i));
      for (Eigen::Index i = 0; i < 9; ++i) out.f64(n.rotation.data()[i]);
    }
    writeList(out, c.velocity);
    writeList(out, c.acceleration);
    out.u64(static_cast<std::uint64_t>(c.multipliers.size()));
    for (Eigen::Index i = 0; i < c.multipliers.size(); ++i) out.f64(c.multipliers(i));
    out.f64(c.time);
    out.f64(c.constraintScale);
    out.u64(c.jointUnwrapped.size());
    for (const double q : c.jointUnwrapped) out.f64(q);
    out.u64(c.jointSpringForces.size());
    for (const double f : c.jointSpringForces) out.f64(f);
    writeList(out, d.pseudoAcceleration);
    out.f64(d.roundOffFloor);
    const std::vector<const ActuatedAngle*> ramps = actuatedRamps();
    out.u64(ramps.size());
    for (const ActuatedAngle* r : ramps) {
      for (const double v : {r->t0, r->dt, r->from, r->to, r->rate0}) out.f64(v);
    }
    writeStateFile(statePath(directory), out.bytes(), owner());
    solver_->discardFactorization();
  }

  // Reads and checks everything before changing anything: a refused file leaves the server as it was.
  void restore(const std::filesystem::path& directory) override {
    const std::filesystem::path file = statePath(directory);
    const std::vector<std::uint8_t> bytes = readStateFile(file, owner());
    state::StateBlobReader in(bytes, kStateKind, kStateVersion, file.string());
    structure::StructuralModel::CarriedState c = built_.model->carriedState();  // sizes of this model
    structure::DynamicSolver::CarriedState d = solver_->carriedState();
    in.count("node count", c.state.size());
    for (structure::NodeState& n : c.state) {
      for (Eigen::Index i = 0; i < 3; ++i) n.position(i) = in.f64("node position");
      for (Eigen::Index i = 0; i < 9; ++i) n.rotation.data()[i] = in.f64("node rotation");
    }
    readList(in, "node velocity", c.velocity, c.velocity.size());
    readList(in, "node acceleration", c.acceleration, c.acceleration.size());
    in.count("multiplier count", static_cast<std::uint64_t>(c.multipliers.size()));
    for (Eigen::Index i = 0; i < c.multipliers.size(); ++i) c.multipliers(i) = in.f64("multiplier");
    c.time = in.f64("time");
    c.constraintScale = in.f64("constraint scale");
    in.count("joint coordinate count", c.jointUnwrapped.size());
    for (double& q : c.jointUnwrapped) q = in.f64("joint coordinate");
    in.count("joint spring count", c.jointSpringForces.size());
    for (double& f : c.jointSpringForces) f = in.f64("joint spring force");
    readList(in, "pseudo-acceleration", d.pseudoAcceleration, d.pseudoAcceleration.size());
    d.roundOffFloor = in.f64("round-off floor");
    const std::vector<const ActuatedAngle*> current = actuatedRamps();
    in.count("actuated coordinate count", current.size());
    std::vector<ActuatedAngle> ramps(current.size());
    for (ActuatedAngle& r : ramps) {
      for (double* v : {&r.t0, &r.dt, &r.from, &r.to, &r.rate0}) *v = in.f64("actuated ramp");
    }
    in.finish();
    built_.model->restoreCarriedState(c);
    solver_->restoreCarriedState(d);
    std::size_t k = 0;
    for (auto& j : built_.joints)
      for (auto& a : j.actuated) *a.ramp = ramps[k++];
  }

 private:
  struct Input {
    std::string producer;
    std::size_t index = 0;
  };
  struct SurfaceBinding {
    std::string surface;
    std::vector<MarkerStation> stations;
  };

  // Static equilibrium in the frame turning at w about the origin; returns the constraint scale used.
  double steadyEquilibrium(const Vec3& w) {
    structure::StructuralModel& m = *built_.model;
    m.clearLoads();
    for (const auto& l : built_.loads) m.addPointLoad(l);
    m.setFrameAngularVelocity(w);
    // Constraint rows scaled like the stiffness (as DynamicSolver does with its iteration matrix).
    Eigen::VectorXd r;
    structure::CscMatrix k = m.jacobianPattern();
    m.setConstraintScale(1.0);
    m.assemble(1.0, r, k);
    double diagonal = 0.0;
    for (int i = 0; i < m.freeDofCount(); ++i)
      if (const int s = k.slot(i, i); s >= 0) diagonal = std::max(diagonal, std::abs(k.values[static_cast<std::size_t>(s)]));
    m.setConstraintScale(diagonal > 0.0 ? diagonal : 1.0);
    // A free shaft is held at its start angle meanwhile (multibody_model.hpp, shaft_holds); without
    // the hold its angle is arbitrary (a singular direction: the BO105 free-shaft case came out
    // turned by -0.071 rad) and the azimuth of the start with it. The hold carries any net torque of
    // the constant loads, as a driver would, deflecting by torque / diagonal.
    for (const int hold : built_.shaft_holds) m.setJointSpringStiffness(hold, diagonal > 0.0 ? diagonal : 1.0);
    structure::StaticSolver solver(m);
    const structure::StaticResult result = solver.solve(1.0);
    for (const int hold : built_.shaft_holds) m.setJointSpringStiffness(hold, 0.0);
    m.setFrameAngularVelocity(Vec3::Zero());
    if (!result.converged) fail("steady-rotation equilibrium (initial_rotation.steady_equilibrium): " + result.failure);
    m.updateJointAngles();
    return m.constraintScale();
  }

  std::filesystem::path statePath(const std::filesystem::path& directory) const {
    return directory / (name_ + ".multibody-state");
  }

  // The actuated joint coordinates' ramps, in case order (joints, then their actuated coordinates).
  std::vector<const ActuatedAngle*> actuatedRamps() const {
    std::vector<const ActuatedAngle*> out;
    for (const auto& j : built_.joints)
      for (const auto& a : j.actuated) out.push_back(a.ramp.get());
    return out;
  }

  std::string owner() const { return fmt::format("participant '{}' (model multibody)", name_); }
  [[noreturn]] void fail(const std::string& message) const { throw std::runtime_error(owner() + ": " + message); }

  static int index(const cf::Case& c, const cf::Participant& p) {
    for (int i = 0; i < c.participants_size(); ++i)
      if (c.participants(i).name() == p.name()) return i;
    return -1;
  }

  Input resolve(const runtime::Directories& actuators, const std::string& channel) const {
    const auto dot = channel.find('.');
    const auto it = actuators.find(channel.substr(0, dot));
    if (it != actuators.end())
      for (std::size_t i = 0; i < it->second.size(); ++i)
        if (it->second[i].name == channel.substr(dot + 1)) return {it->first, i};
    fail(fmt::format("actuator '{}' is published by no controller of the case", channel));
  }

  double value(const runtime::StepInputs& in, const Input& input) const {
    const auto it = in.signals.find(input.producer);
    if (it == in.signals.end() || input.index >= it->second.size())
      fail(fmt::format("no actuator values from '{}' at level {}", input.producer, in.level));
    return it->second[input.index];
  }

  void bindMarkers(const cf::Case& c, const cf::Participant& p) {
    const structure::StructuralModel& m = *built_.model;
    for (const std::string& surface : p.surfaces()) {
      const cf::MbMarker* marker = nullptr;
      for (const auto& mk : config_.markers())
        if (mk.surface() == surface) marker = &mk;
      const cf::Surface* s = nullptr;
      for (const auto& sf : c.surfaces())
        if (sf.name() == surface) s = &sf;
      if (marker == nullptr || s == nullptr) fail(fmt::format("surface '{}' has no marker or no definition", surface));
      if (marker->station_nodes_size() > 0 && marker->station_nodes_size() != s->stations_size())
        fail(fmt::format("marker of surface '{}': expected one station_nodes entry per station ({}), found {}", surface,
                         s->stations_size(), marker->station_nodes_size()));
      const Mat3 r = frameRotation(marker->rotation());
      const Vec3 t = vec(marker->translation());
      SurfaceBinding binding{surface, {}};
      for (int k = 0; k < s->stations_size(); ++k) {
        const Vec3 p0 = r * vec(s->stations(k).reference_point()) + t;
        int node = -1;
        if (marker->station_nodes_size() > 0) {
          node = built_.nodes.at(marker->station_nodes(k));
        } else {
          double best = std::numeric_limits<double>::infinity();
          for (const auto& name : marker->nodes()) {
            const int id = built_.nodes.at(name);
            const double d = (m.referenceState()[static_cast<std::size_t>(id)].position - p0).norm();
            if (d < best) best = d, node = id;
          }
        }
        binding.stations.push_back(bindStation(node, m.referenceState()[static_cast<std::size_t>(node)], p0, r));
      }
      bindings_.push_back(std::move(binding));
    }
    nodalLoads_.assign(static_cast<std::size_t>(m.nodeCount()), Vec6::Zero());
    for (const SurfaceBinding& b : bindings_)
      for (const MarkerStation& st : b.stations) loadedNodes_.push_back(st.node);
    std::sort(loadedNodes_.begin(), loadedNodes_.end());
    loadedNodes_.erase(std::unique(loadedNodes_.begin(), loadedNodes_.end()), loadedNodes_.end());
    for (const auto& sensor : config_.sensors()) {
      sensors_.push_back(resolveSensor(sensor));
      std::string where = sensor.frame_node().empty() ? "model frame" : "frame of node '" + sensor.frame_node() + "'";
      const char* axis = sensor.component() == 0 ? "x" : sensor.component() == 1 ? "y" : "z";
      const std::string kind = cf::MbSensor::Kind_Name(sensor.kind());
      std::string description =
          sensor.kind() == cf::MbSensor::JOINT_ANGLE || sensor.kind() == cf::MbSensor::JOINT_RATE
              ? fmt::format("{} of joint '{}'", kind, sensor.target())
          : sensor.kind() == cf::MbSensor::BEAM_FORCE || sensor.kind() == cf::MbSensor::BEAM_MOMENT
              ? fmt::format("{} component {} (section frame, first Gauss point) of beam '{}'", kind,
                            sensor.component() + 1, sensor.target())
              : fmt::format("{} {} ({}) of '{}'{}", kind, axis, where, sensor.target(),
                            sensor.relative() ? ", minus the reference" : "");
      if (sensor.kind() == cf::MbSensor::JOINT_COORDINATE || sensor.kind() == cf::MbSensor::JOINT_COORDINATE_RATE ||
          sensor.kind() == cf::MbSensor::JOINT_DRIVE_FORCE)
        description = fmt::format("{} {} of joint '{}'", kind, sensor.coordinate(), sensor.target());
      channels_.push_back({sensor.name(), unitOf(config_, sensor), description});
    }
    channels_.push_back({"newton_iterations", "-", "Newton iterations of the last coupling step, all substeps"});
  }

  // Coupled loads(n) on the nodes (dead, held over the step) plus the constant loads and the torques.
  // The nodes that carry stations are fixed at binding (loadedNodes_, ascending) and the nodal sums
  // live in a kept buffer: no allocation per step, the same sums in the same order as before.
  void applyLoads(const runtime::StepInputs& in) {
    structure::StructuralModel& m = *built_.model;
    m.clearLoads();
    for (const auto& l : built_.loads) m.addPointLoad(l);
    std::vector<Vec6>& nodal = nodalLoads_;
    for (const int n : loadedNodes_) nodal[static_cast<std::size_t>(n)].setZero();
    for (const SurfaceBinding& b : bindings_) {
      const auto it = in.surfaces.find(b.surface);
      if (it == in.surfaces.end()) fail(fmt::format("no loads for surface '{}' at level {}", b.surface, in.level));
      if (it->second.size() != b.stations.size() * ld::kStride)
        fail(fmt::format("surface '{}': expected {} load values ({} stations x {}), found {}", b.surface,
                         b.stations.size() * ld::kStride, b.stations.size(), ld::kStride, it->second.size()));
      for (std::size_t k = 0; k < b.stations.size(); ++k) {
        const MarkerStation& st = b.stations[k];
        const structure::NodeState& node = m.state()[static_cast<std::size_t>(st.node)];
        const Vec3 point = node.position + node.rotation * st.offset;
        nodal[static_cast<std::size_t>(st.node)] += stationLoadOnNode(point, node.position, &it->second[k * ld::kStride]);
      }
    }
    for (const int n : loadedNodes_) {
      const Vec6& f = nodal[static_cast<std::size_t>(n)];
      m.addPointLoad({n, f.head<3>(), f.tail<3>(), false});
    }
    for (const auto& [torque, input] : torque_inputs_)
      m.addPointLoad({torque->node, Vec3::Zero(), (torque->scale * value(in, input) + torque->offset) * torque->axis, true});
  }

  void write(runtime::StepOutputs& out) const {
    writeMarkers(out);
    writeSensors(out);
  }

  void writeMarkers(runtime::StepOutputs& out) const {
    const structure::StructuralModel& m = *built_.model;
    for (const SurfaceBinding& b : bindings_) {
      std::vector<double> data(b.stations.size() * kin::kStride);
      for (std::size_t k = 0; k < b.stations.size(); ++k) {
        const auto n = static_cast<std::size_t>(b.stations[k].node);
        markerKinematics(b.stations[k], m.state()[n], m.velocities()[n], m.accelerations()[n], &data[k * kin::kStride]);
      }
      out.surfaces[b.surface] = std::move(data);
    }
  }

  void writeSensors(runtime::StepOutputs& out) const {
    out.sensors.clear();
    for (const ResolvedSensor& s : sensors_) out.sensors.push_back(sensor(s));
    out.sensors.push_back(iterations_);
  }

  // A sensor with its names resolved to ids once, at binding (sensor() runs every step).
  struct ResolvedSensor {
    cf::MbSensor::Kind kind = cf::MbSensor::KIND_UNSET;
    int component = 0;
    int frame_node = -1;  // -1: model frame
    int node = -1;        // node sensors
    int joint = -1;       // joint sensors: the StructuralModel joint id
    int coordinate = 0;
    bool relative = false;
    MultibodyBeam beam;   // beam sensors
  };

  static bool nodeSensor(cf::MbSensor::Kind k) {
    using K = cf::MbSensor;
    return k == K::NODE_POSITION || k == K::NODE_VELOCITY || k == K::NODE_ROTATION || k == K::NODE_ANGULAR_VELOCITY;
  }
  static bool jointSensor(cf::MbSensor::Kind k) {
    using K = cf::MbSensor;
    return k == K::JOINT_ANGLE || k == K::JOINT_RATE || k == K::JOINT_FORCE || k == K::JOINT_MOMENT ||
           k == K::JOINT_COORDINATE || k == K::JOINT_COORDINATE_RATE || k == K::JOINT_DRIVE_FORCE;
  }

  ResolvedSensor resolveSensor(const cf::MbSensor& s) const {
    using K = cf::MbSensor;
    ResolvedSensor r;
    r.kind = s.kind();
    r.component = static_cast<int>(s.component());
    r.frame_node = s.frame_node().empty() ? -1 : built_.nodes.at(s.frame_node());
    r.coordinate = static_cast<int>(s.coordinate());
    r.relative = s.relative();
    if (nodeSensor(s.kind())) r.node = built_.nodes.at(s.target());
    if (jointSensor(s.kind())) r.joint = built_.joints[static_cast<std::size_t>(built_.joint_by_name.at(s.target()))].id;
    if (s.kind() == K::BEAM_FORCE || s.kind() == K::BEAM_MOMENT) r.beam = built_.beams.at(s.target());
    return r;
  }

  double sensor(const ResolvedSensor& s) const {
    const structure::StructuralModel& m = *built_.model;
    const int c = s.component;
    const Mat3 frame = s.frame_node < 0 ? Mat3::Identity() : m.state()[static_cast<std::size_t>(s.frame_node)].rotation;
    const auto inFrame = [&](const Vec3& v) { return (frame.transpose() * v)(c); };
    using K = cf::MbSensor;
    if (nodeSensor(s.kind)) {
      const auto n = static_cast<std::size_t>(s.node);
      const structure::NodeState& q = m.state()[n];
      if (s.kind == K::NODE_POSITION)
        return inFrame(s.relative ? Vec3(q.position - m.referenceState()[n].position) : q.position);
      if (s.kind == K::NODE_VELOCITY) return inFrame(m.velocities()[n].head<3>());
      if (s.kind == K::NODE_ANGULAR_VELOCITY) return inFrame(m.velocities()[n].tail<3>());
      return inFrame(structure::logMap(q.rotation * m.referenceState()[n].rotation.transpose()));
    }
    if (jointSensor(s.kind)) {
      const int id = s.joint;
      const int k = s.coordinate;
      if (s.kind == K::JOINT_ANGLE) return m.jointAngle(id);
      if (s.kind == K::JOINT_RATE) return m.jointCoordinateRate(id, 0);
      if (s.kind == K::JOINT_COORDINATE) return m.jointCoordinate(id, k);
      if (s.kind == K::JOINT_COORDINATE_RATE) return m.jointCoordinateRate(id, k);
      if (s.kind == K::JOINT_DRIVE_FORCE) return m.jointDriveForce(id, k);
      // The constraints' load on node_b: force, and moment about node_b (StructuralModel::jointForceOnB).
      const Vec6 load = m.jointForceOnB(id);
      return inFrame(s.kind == K::JOINT_FORCE ? Vec3(load.head<3>()) : Vec3(load.tail<3>()));
    }
    if (s.kind == K::BEAM_FORCE || s.kind == K::BEAM_MOMENT) {
      const int offset = s.kind == K::BEAM_FORCE ? 0 : 3;
      if (s.beam.three_node) return sectional<3>(m.beams3()[static_cast<std::size_t>(s.beam.index)])(offset + c);
      return sectional<2>(m.beams2()[static_cast<std::size_t>(s.beam.index)])(offset + c);
    }
    return 0.0;
  }

  template <int N>
  Vec6 sectional(const structure::BeamElement<N>& beam) const {
    std::array<structure::NodeState, N> states;
    for (int i = 0; i < N; ++i)
      states[static_cast<std::size_t>(i)] = built_.model->state()[static_cast<std::size_t>(beam.nodes()[static_cast<std::size_t>(i)])];
    return beam.section().stiffness * beam.strains(states)[0];
  }

  std::string name_;
  cf::Multibody config_;
  MultibodyModel built_;
  std::unique_ptr<structure::DynamicSolver> solver_;
  int substeps_ = 1;
  double options_dt_ = 0.0;  // s, substep
  int iterations_ = 0;
  MultibodyProfile profile_;
  std::vector<SurfaceBinding> bindings_;
  std::vector<int> loadedNodes_;   // nodes carrying stations, ascending
  std::vector<Vec6> nodalLoads_;   // per node, the station loads' sum (applyLoads)
  std::vector<protocol::Channel> channels_;
  std::vector<ResolvedSensor> sensors_;  // config_.sensors(), resolved
  std::vector<std::pair<ActuatedCoordinate*, Input>> joint_inputs_;
  std::vector<std::pair<const MultibodyTorque*, Input>> torque_inputs_;
  std::vector<std::pair<const MultibodyJointForce*, Input>> force_inputs_;
};

}  // namespace

std::vector<protocol::Channel> multibodyChannels(const cf::Participant& p) {
  std::vector<protocol::Channel> out;
  for (const auto& s : p.multibody().sensors()) out.push_back({s.name(), unitOf(p.multibody(), s), ""});
  out.push_back({"newton_iterations", "-", ""});
  return out;
}

std::unique_ptr<runtime::Server> makeMultibody(const cf::Case& c, const cf::Participant& p) {
  return std::make_unique<MultibodyServer>(c, p);
}

std::optional<MultibodyProfile> multibodyProfile(const runtime::Server& server) {
  if (const auto* m = dynamic_cast<const MultibodyServer*>(&server)) return m->profile();
  return std::nullopt;
}

}  // namespace swashplate::adapters
