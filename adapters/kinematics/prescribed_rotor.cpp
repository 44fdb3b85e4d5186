#include "adapters/kinematics/prescribed_rotor.hpp"

#include "case.pb.h"
#include "hub/protocol/layout.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace swashplate::adapters {

namespace {

namespace kin = protocol::kinematics;
constexpr double kDeg = std::numbers::pi / 180.0;

// theta(psi) = a0 + a1c cos psi + a1s sin psi and its first two time derivatives at psi_dot = omega.
struct Harmonic {
  double value, rate, acceleration;
};
Harmonic harmonic(double a0, double a1c, double a1s, double psi, double omega) {
  const double c = std::cos(psi), s = std::sin(psi);
  return {a0 + a1c * c + a1s * s, omega * (-a1c * s + a1s * c), -omega * omega * (a1c * c + a1s * s)};
}

void put(double* out, std::size_t at, const Eigen::Vector3d& v) {
  out[at] = v.x();
  out[at + 1] = v.y();
  out[at + 2] = v.z();
}

}  // namespace

void prescribedRotorStation(const PrescribedRotorMotion& m, double blade_azimuth, double t,
                            const Eigen::Vector3d& blade_point, double* out) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const double psi = m.azimuth_0 + blade_azimuth + m.omega * t;
  const Harmonic beta = harmonic(m.beta_0, m.beta_1c, m.beta_1s, psi, m.omega);
  const Harmonic theta = harmonic(m.theta_0, m.theta_1c, m.theta_1s, psi, m.omega);
  // R = A B C: azimuth about +z, flap about -y (tip up), pitch about x (nose up).
  const Eigen::Matrix3d a = Eigen::AngleAxisd(psi, z).toRotationMatrix();
  const Eigen::Matrix3d b = Eigen::AngleAxisd(-beta.value, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d c = Eigen::AngleAxisd(theta.value, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d r = a * b * c;
  const Eigen::Vector3d flap_axis = -(a * Eigen::Vector3d::UnitY());  // inertial, flap rotates about it
  const Eigen::Vector3d pitch_axis = a * b * Eigen::Vector3d::UnitX();  // inertial feathering axis

  // Spatial angular velocities of the chain A, AB, ABC and their derivatives (each axis turns
  // with the velocity of the frames before it).
  const Eigen::Vector3d w_a = m.omega * z;
  const Eigen::Vector3d w_ab = w_a + beta.rate * flap_axis;
  const Eigen::Vector3d w = w_ab + theta.rate * pitch_axis;
  const Eigen::Vector3d dw = beta.acceleration * flap_axis + beta.rate * w_a.cross(flap_axis) +
                             theta.acceleration * pitch_axis + theta.rate * w_ab.cross(pitch_axis);

  // x = A h + A B C (p - h): the hinge turns with the hub, the blade point with the whole chain.
  const Eigen::Vector3d hinge = a * Eigen::Vector3d(m.hinge, 0.0, 0.0);
  const Eigen::Vector3d arm = r * (blade_point - Eigen::Vector3d(m.hinge, 0.0, 0.0));
  const Eigen::Vector3d position = hinge + arm;
  const Eigen::Vector3d velocity = w_a.cross(hinge) + w.cross(arm);
  const Eigen::Vector3d acceleration = w_a.cross(w_a.cross(hinge)) + dw.cross(arm) + w.cross(w.cross(arm));

  const Eigen::Quaterniond q(r);
  put(out, kin::kPosition, position);
  out[kin::kOrientation] = q.w();
  out[kin::kOrientation + 1] = q.x();
  out[kin::kOrientation + 2] = q.y();
  out[kin::kOrientation + 3] = q.z();
  put(out, kin::kVelocity, velocity);
  put(out, kin::kAngularVelocity, w);
  put(out, kin::kAcceleration, acceleration);
  put(out, kin::kAngularAcceleration, dw);
}

namespace {

class PrescribedRotor final : public runtime::Server {
 public:
  PrescribedRotor(const casefile::Case& c, const casefile::Participant& p) {
    const casefile::PrescribedRotor& cfg = p.prescribed_rotor();
    if (!(cfg.rotor_speed() > 0.0))
      throw std::invalid_argument(fmt::format("participant '{}': prescribed_rotor.rotor_speed must be > 0 rad/s "
                                              "(the rotor turns positive about +z), found {}",
                                              p.name(), cfg.rotor_speed()));
    if (cfg.flap_hinge() < 0.0)
      throw std::invalid_argument(fmt::format("participant '{}': prescribed_rotor.flap_hinge must be >= 0 m, found {}",
                                              p.name(), cfg.flap_hinge()));
    if (p.surfaces_size() < 1)
      throw std::invalid_argument(fmt::format("participant '{}': prescribed_rotor needs at least one blade surface",
                                              p.name()));
    motion_ = {cfg.rotor_speed(),
               cfg.azimuth_0_deg() * kDeg,
               cfg.collective_deg() * kDeg,
               cfg.cyclic_cos_deg() * kDeg,
               cfg.cyclic_sin_deg() * kDeg,
               cfg.flap_hinge(),
               (cfg.precone_deg() + cfg.flap_0_deg()) * kDeg,
               cfg.flap_cos_deg() * kDeg,
               cfg.flap_sin_deg() * kDeg};
    const int blades = p.surfaces_size();
    for (int k = 0; k < blades; ++k) {
      Blade blade{p.surfaces(k), 2.0 * std::numbers::pi * k / blades, {}};
      for (const auto& s : c.surfaces())
        if (s.name() == blade.surface)
          for (const auto& st : s.stations())
            blade.points.emplace_back(st.reference_point().x(), st.reference_point().y(), st.reference_point().z());
      blades_.push_back(std::move(blade));
    }
  }

  std::string model() const override { return "prescribed_rotor"; }
  std::vector<protocol::Channel> sensorChannels() const override { return prescribedRotorChannels(); }

  void initialize(const runtime::StepInputs& in, runtime::StepOutputs& out) override { write(in.time, out); }

  // The motion is prescribed: the coupled loads are not used. Time from the step index (t_n+1).
  void advance(const runtime::StepContext& ctx, const runtime::StepInputs&, runtime::StepOutputs& out) override {
    write(ctx.time + ctx.dt, out);
  }

 private:
  struct Blade {
    std::string surface;
    double azimuth;  // rad, 2 pi k / N
    std::vector<Eigen::Vector3d> points;  // m, undeformed blade frame
  };

  void write(double t, runtime::StepOutputs& out) const {
    for (const Blade& b : blades_) {
      std::vector<double> data(b.points.size() * kin::kStride);
      for (std::size_t i = 0; i < b.points.size(); ++i)
        prescribedRotorStation(motion_, b.azimuth, t, b.points[i], data.data() + i * kin::kStride);
      out.surfaces[b.surface] = std::move(data);
    }
    const double psi = motion_.azimuth_0 + motion_.omega * t;
    const Harmonic theta = harmonic(motion_.theta_0, motion_.theta_1c, motion_.theta_1s, psi, motion_.omega);
    const Harmonic beta = harmonic(motion_.beta_0, motion_.beta_1c, motion_.beta_1s, psi, motion_.omega);
    out.sensors = {std::remainder(psi, 2.0 * std::numbers::pi) / kDeg, theta.value / kDeg, beta.value / kDeg};
  }

  PrescribedRotorMotion motion_;
  std::vector<Blade> blades_;
};

}  // namespace

std::vector<protocol::Channel> prescribedRotorChannels() {
  return {{"azimuth", "deg", "azimuth of blade 0 (first surface), wrapped to -180..180, 0 over the tail (+x)"},
          {"pitch", "deg", "pitch of blade 0, theta_0 + theta_1c cos psi + theta_1s sin psi, nose up"},
          {"flap", "deg", "flap of blade 0 including precone, tip up"}};
}

std::unique_ptr<runtime::Server> makePrescribedRotor(const casefile::Case& c, const casefile::Participant& p) {
  return std::make_unique<PrescribedRotor>(c, p);  // a throw becomes FAILED at INITIALIZE (runtime)
}

}  // namespace swashplate::adapters
