// The case's Multibody block (idl/case.proto) as a solvers/structure model: checks with field
// paths, the build, and the bookkeeping the server needs (names -> ids, joint multipliers, actuated
// drivers). The server (multibody_server.cpp) and case validation (adapters/models.cpp) share it,
// so `swashplate check` rejects exactly what the server would.
#pragma once

#include "case.pb.h"
#include "solvers/structure/structural_model.hpp"

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace swashplate::adapters {

// One problem in a Multibody block; `field` is relative to the participant ("multibody.beams[2].nodes[0]").
struct MultibodyProblem {
  std::string field;
  std::string message;
};

// A joint coordinate driven by an actuator channel: over each coupling step phi goes from `from` at t0 to
// `to` at t0 + dt along a cubic Hermite curve whose rates are the previous step's end rate and this
// step's secant (to - from)/dt, so angle AND rate are continuous across steps. A linear ramp (rate
// jumps every step) makes the index-3 generalized-alpha velocities ring about the ramp rate (the
// first step of a ramp from rest reads ~2x its rate), and the aero would see that pitch rate.
struct ActuatedAngle {
  double t0 = 0.0, dt = 1.0, from = 0.0, to = 0.0, rate0 = 0.0;
  double rate1() const { return (to - from) / dt; }
  // The next step, towards `target`, starting where and how fast this one ends.
  ActuatedAngle next(double t_start, double step, double target) const {
    return {t_start, step, to, target, rate1()};
  }
  double value(double t) const;
  double rate(double t) const;
  double acceleration(double t) const;
};

// A joint coordinate driven by an actuator channel: q = scale u + offset along the ramp.
struct ActuatedCoordinate {
  int coordinate = 0;
  std::shared_ptr<ActuatedAngle> ramp;
  std::string actuator;                     // "participant.channel"
  double scale = 1.0, offset = 0.0;         // q = scale u + offset
};

struct MultibodyJoint {
  std::string name;
  casefile::MbJoint::Type type = casefile::MbJoint::TYPE_UNSET;
  int id = -1;                // joint id in the StructuralModel
  int first_multiplier = 0;   // index into StructuralModel::multipliers()
  int node_a = -1, node_b = 0;  // -1: ground
  std::vector<ActuatedCoordinate> actuated;  // coordinates driven by actuator channels
};

// A generalized force on a joint coordinate from an actuator (MbJointForce), applied through a
// StructuralModel joint spring of zero stiffness (JointSpringDamper::force).
struct MultibodyJointForce {
  int element = 0;  // joint spring id in the StructuralModel
  std::string actuator;
  double scale = 1.0, offset = 0.0;
};

struct MultibodyTorque {
  int node = 0;
  structure::Vec3 axis = structure::Vec3::UnitZ();  // node material frame
  std::string actuator;
  double scale = 1.0, offset = 0.0;
};

struct MultibodyBeam {
  bool three_node = false;
  int index = 0;  // into StructuralModel::beams2() or beams3()
};

struct MultibodyModel {
  std::unique_ptr<structure::StructuralModel> model;
  std::map<std::string, int> nodes;  // name -> node id (the order of Multibody.nodes)
  std::vector<std::string> node_names;
  std::map<std::string, MultibodyBeam> beams;
  std::vector<MultibodyJoint> joints;  // in case order
  std::map<std::string, int> joint_by_name;
  std::vector<MultibodyTorque> torques;
  std::vector<MultibodyJointForce> joint_forces;
  std::vector<structure::PointLoad> loads;  // the constant point loads
  // Joint springs (stiffness 0) on every free revolute about the spin axis, through it, when
  // initial_rotation.steady_equilibrium: a free shaft is a mechanism of the rotating-frame statics
  // (nothing resists the rotor turning about its axis), so the equilibrium holds it with these
  // (MultibodyServer) and releases them for the dynamics.
  std::vector<int> shaft_holds;
};

// Every problem of the block that can be found without the rest of the case: names and references,
// sections (21 entries, symmetric positive definite stiffness, positive semi-definite mass), masses,
// joints, frames, sensors, solver options, markers against `surfaces`; then, if all of that is fine,
// an unconstrained mechanism (see below). Empty: valid.
std::vector<MultibodyProblem> checkMultibody(const casefile::Multibody& config,
                                             const std::vector<std::string>& surfaces);

// The solver's joint type of a case joint type (assumes a valid type).
structure::JointType jointType(casefile::MbJoint::Type type);

// Builds and finalizes the model. `lock_joints`: every free joint coordinate becomes driven at a
// constant value and spherical joints clamps (the mechanism check). Throws std::invalid_argument listing the problems
// of checkMultibody (without the mechanism check) when the block is invalid.
MultibodyModel buildMultibody(const casefile::Multibody& config, bool lock_joints = false);

// Mechanism check: with every joint locked, the static tangent (stiffness and constraint Jacobian) at
// the reference configuration must be regular. A DOF that no joint holds, directly or through beams, is
// named by its node ("multibody.nodes[3]", "rotation about z"); a redundant joint by the joint.
std::vector<MultibodyProblem> checkMechanism(const casefile::Multibody& config);

// The orientation an MbFrame describes (material -> model); assumes it passed checkMultibody.
structure::Mat3 frameRotation(const casefile::MbFrame& frame);

// The sectional stiffness and mass of an MbSection (full or shorthand form).
structure::BeamSection beamSection(const casefile::MbSection& section);

}  // namespace swashplate::adapters
