#pragma once
// TEST PHYSICS. The "split oscillator" used to prove the hub before any rotor physics exists:
//
//   wall -k1- m1 -k2- m2 -k3- wall
//
// Mass 1 plays the structure role: it publishes its displacement x1 (and v1, a1) as the kinematics of
// one node and receives the coupling force F on mass 1 as its load. Mass 2 plays the aero role: it
// receives x1 and returns F = k2 (x2 - x1). Nothing here knows about DDS or protobuf; the adapters wrap
// these classes, and runStaggered() is the in-process reference the distributed run must match bit for
// bit.
//
// Units: SI (kg, N/m, m, m/s, s).

#include <array>
#include <vector>

namespace swashplate::testphysics {

// One mass of the split oscillator. k_wall is the spring to the mass's own wall (k1 for mass 1, k3 for
// mass 2); k_coupling is k2, the spring between the masses, which both sides must state identically.
// substeps: classical RK4 sub-steps per advance() call.
// All values must be finite, mass > 0, k_wall >= 0, k_coupling > 0 (an uncoupled split oscillator proves
// nothing about coupling, and the consistency check of MonolithicOscillator would be vacuous), and
// substeps >= 1; constructors throw std::invalid_argument otherwise.
struct MassParams {
  double mass;        // kg
  double k_wall;      // N/m
  double k_coupling;  // N/m
  double x0;          // m, initial displacement
  double v0;          // m/s, initial velocity
  unsigned substeps = 1;
};

struct MassState {
  double x;  // m
  double v;  // m/s
  double a;  // m/s^2
};

// Mass 1 (structure role): m x'' = -k_wall x + F, with F the coupling force received from the aero side.
class StructureMass {
public:
  // Everything needed to resume bit-identically, including the held force: without it a restored run
  // would integrate its next step with a different load than the original.
  struct Checkpoint {
    double x;
    double v;
    double force;
  };

  explicit StructureMass(MassParams params);

  // a is consistent with the currently held force: a = (-k_wall x + F) / m. Before the first setForce()
  // the held force is 0.
  [[nodiscard]] MassState state() const;

  // Coupling force held constant over the next advance() (zero-order hold), which is what an explicit
  // staggered scheme does: the structure only ever knows the load sampled at the last exchange.
  void setForce(double force);
  [[nodiscard]] double force() const { return force_; }

  // Integrates over dt with params.substeps classical RK4 sub-steps. Throws std::invalid_argument if dt
  // is not finite and > 0.
  void advance(double dt);

  [[nodiscard]] Checkpoint save() const { return {x_, v_, force_}; }
  void restore(const Checkpoint& checkpoint);

  [[nodiscard]] const MassParams& params() const { return params_; }

private:
  [[nodiscard]] double acceleration(double x) const;

  MassParams params_;
  double x_;
  double v_;
  double force_ = 0.0;
};

// Mass 2 (aero role): m x'' = -k_wall x - k_coupling (x - x_other(t)), x_other being mass 1's
// displacement as received from the structure side.
class AeroMass {
public:
  // x_other is the mass-1 displacement last integrated against (needed so state().a survives a restore).
  struct Checkpoint {
    double x;
    double v;
    double x_other;
  };

  explicit AeroMass(MassParams params);

  // a = (-k_wall x - k_coupling (x - x_other)) / m with x_other the value at the end of the last
  // advance(), i.e. consistent with the data this mass was last integrated against. Before the first
  // advance the coupling spring is taken at rest (no coupling load yet, like StructureMass before its
  // first setForce()). state(x_other) gives the value for any other x_other.
  [[nodiscard]] MassState state() const { return state(x_other_); }
  [[nodiscard]] MassState state(double x_other) const;

  // Integrates over dt with params.substeps RK4 sub-steps, x_other linearly interpolated from
  // x_other_begin at the start of the step to x_other_end at its end. The serial scheme passes
  // x1(n), x1(n+1); the parallel scheme passes x1(n), x1(n) (held). Throws std::invalid_argument if dt
  // is not finite and > 0.
  void advance(double dt, double x_other_begin, double x_other_end);

  // k_coupling (x - x_other): the force the coupling spring exerts on the OTHER mass (mass 1), i.e. the
  // load this side returns.
  [[nodiscard]] double couplingForce(double x_other) const;

  [[nodiscard]] Checkpoint save() const { return {x_, v_, x_other_}; }
  void restore(const Checkpoint& checkpoint);

  [[nodiscard]] const MassParams& params() const { return params_; }

private:
  [[nodiscard]] double acceleration(double x, double x_other) const;

  MassParams params_;
  double x_;
  double v_;
  double x_other_;
};

// Analytic solution of the full 2-DOF system M x'' + K x = 0, M = diag(m1, m2),
// K = [[k1 + k2, -k2], [-k2, k2 + k3]], by normal modes computed once in the constructor.
class MonolithicOscillator {
public:
  struct Solution {
    double x1, v1, a1;
    double x2, v2, a2;
  };

  // Throws std::invalid_argument if either MassParams is invalid or the two k_coupling values disagree
  // (relative difference above 1e-12; the message names both values).
  MonolithicOscillator(MassParams structure, MassParams aero);

  [[nodiscard]] Solution at(double t) const;

  // Natural (circular) frequencies in rad/s, ascending.
  [[nodiscard]] std::array<double, 2> naturalFrequencies() const { return omega_; }

  // Total mechanical energy (J) of a state: kinetic plus the three springs. Accelerations are ignored.
  [[nodiscard]] double energy(const Solution& s) const;

private:
  double m1_, m2_, k1_, k2_, k3_;
  std::array<double, 2> omega_{};
  // Column j is mode j, M-normalised (phi_j^T M phi_j = 1): modes_[row][mode].
  std::array<std::array<double, 2>, 2> modes_{};
  std::array<double, 2> q0_{};   // modal displacements at t = 0
  std::array<double, 2> qd0_{};  // modal velocities at t = 0
};

enum class Scheme { Serial, Parallel };

// One row of the reference history, taken after step n (n = 0 is the initial state).
struct Sample {
  double t;   // s, computed as n * dt (not accumulated) so every implementation gets the same value
  double x1;  // m
  double v1;  // m/s
  double x2;  // m
  double v2;  // m/s
  double F;   // N, coupling force on mass 1 that the structure holds over step n (i.e. F(n))
};

// Pure in-process reference driver: exactly the operations the distributed run performs, in the same
// order and with the same arguments, so a DDS run can be compared to it bit for bit.
//
//   initialize:      structure publishes x1(0); F(0) = aero.couplingForce(x1(0)); structure.setForce(F(0)).
//   serial step n:   structure.advance(dt)                    -> x1(n+1) published;
//                    aero.advance(dt, x1(n), x1(n+1));
//                    F(n+1) = aero.couplingForce(x1(n+1));  structure.setForce(F(n+1)).
//   parallel step n: (both from data lagged to t(n))
//                    structure.advance(dt) with F(n);
//                    aero.advance(dt, x1(n), x1(n));
//                    F(n+1) = aero.couplingForce(x1(n));    structure.setForce(F(n+1)).
//
// Returns steps + 1 samples (the initial state, then one per step). Throws std::invalid_argument if dt
// is not finite and > 0, steps < 0, or the params are invalid.
//
// Expected convergence: both explicit staggered schemes are FIRST order in dt globally, however many RK4
// substeps the masses use. Each mass is integrated to O(h^4), but the coupling data are not: the force
// seen by mass 1 is held (zero-order hold) over the step, so on average mass 1 sees F(t - dt/2), an
// O(dt) defect in its equation of motion every step; summed over T/dt steps it gives an O(dt) global
// error. The serial (Gauss-Seidel) scheme lags only the force: F(n) = k2 (x2(n) - x1(n)) is held for
// a mean lag of dt/2 on both terms, while aero interpolates x1 linearly between two known values
// (O(dt^2) locally). The parallel (Jacobi) scheme lags both coupling quantities: aero holds x1(n) over
// the step (mean lag dt/2), and the force it returns is k2 (x2(n+1) - x1(n)), which mass 1 then holds
// over the following step (mean lag dt/2 on x2, 3 dt/2 on x1). To first order the lags act as a
// velocity-proportional term dt C x' with negative diagonal (energy injection); C has larger entries for
// the parallel scheme, hence its larger error constant at every dt (the validation tests derive the
// ratio from this modified equation).
[[nodiscard]] std::vector<Sample> runStaggered(MassParams structure, MassParams aero, double dt, int steps,
                                               Scheme scheme);

}  // namespace swashplate::testphysics
