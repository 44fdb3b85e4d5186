#pragma once
// Test fixtures: straight cantilevers along x, clamped at x = 0, and rigid bodies on nodes.
#include "solvers/structure/structural_model.hpp"

namespace swashplate::structure::testing {

struct Cantilever {
  StructuralModel model;
  int tip = 0;
};

// The root clamped by elimination (clampNode), or with clampByJoint by a clamp joint to the ground
// (Lagrange multipliers).
inline Cantilever makeCantilever(int elements, int nodesPerElement, double length, const BeamSection& section,
                                 bool clampByJoint = false) {
  Cantilever c;
  const int nNodes = elements * (nodesPerElement - 1) + 1;
  for (int i = 0; i < nNodes; ++i) {
    c.model.addNode(Vec3(length * i / (nNodes - 1), 0.0, 0.0));
  }
  for (int e = 0; e < elements; ++e) {
    if (nodesPerElement == 2) {
      c.model.addBeam2({e, e + 1}, section);
    } else {
      c.model.addBeam3({2 * e, 2 * e + 1, 2 * e + 2}, section);
    }
  }
  if (clampByJoint) {
    JointSpec clamp;  // default: a clamp of node 0 to the ground
    c.model.addJoint(clamp);
  } else {
    c.model.clampNode(0);
  }
  c.tip = nNodes - 1;
  return c;
}

// A rigid body with a diagonal inertia about its centre of mass (node material frame).
inline int addBody(StructuralModel& model, int node, double mass, const Vec3& offset, const Vec3& inertia) {
  RigidBody body;
  body.node = node;
  body.mass = mass;
  body.offset = offset;
  body.inertia = inertia.asDiagonal();
  return model.addRigidBody(body);
}

// Spherical pendulum: a rigid body (1 kg, centre of mass 1 m out along x, small inertia) on a node
// at the origin joined to the ground by a spherical joint, under gravity -9.81 z; finalized, with
// the node turning about z at 1.5 rad/s. Returns the body.
inline RigidBody makeSphericalPendulum(StructuralModel& model) {
  const int n = model.addNode(Vec3::Zero());
  RigidBody body;
  body.node = n;
  body.mass = 1.0;
  body.offset = Vec3(1.0, 0.0, 0.0);
  body.inertia = Vec3(1e-3, 0.02, 0.03).asDiagonal();
  model.addRigidBody(body);
  model.addJoint({JointType::Spherical, -1, n, Vec3::UnitZ(), std::nullopt});
  model.setGravity(Vec3(0.0, 0.0, -9.81));
  model.finalize();
  model.velocities()[static_cast<std::size_t>(n)] << 0.0, 0.0, 0.0, 0.0, 0.0, 1.5;
  return body;
}

}  // namespace swashplate::structure::testing
