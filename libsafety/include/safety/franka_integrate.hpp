// One control period of the simulated Franka: integrates the rigid-body dynamics
//   M(q) ddq + C(q,dq) dq + g(q) + tau_f(dq) = tau
// over dt with the commanded torque tau held constant (zero-order hold: the real Franka applies
// each 1 kHz torque command for the whole millisecond). Joint friction tau_f is the Gaz et al.
// model (FrankaModel::friction) and, unlike tau, is re-evaluated inside the step.
//
// Integrator: classical fourth-order Runge-Kutta with `substeps` equal substeps.
// Why (measured on the unforced, frictionless arm falling from q_ready and from a bent pose for
// 2 s, energy error relative to the peak kinetic energy of about 75-80 J):
//   RK4 at 1 ms:               5e-8 and 3e-7   (franka_integrate_test)
//   explicit midpoint at 1 ms: 6e-4 and 7e-4   (two stages fewer, but at the edge of a 1e-3 budget)
//   semi-implicit Euler, 1 ms: 7e-2 and 3e-1   (not symplectic here: M depends on q, so the
//                              Hamiltonian is not separable in (q, dq))
// RK4 costs 4 stages per millisecond, each one articulated-body forward-dynamics pass
// (franka_forward_dynamics); the first stage reuses the model update of the current state (ddq0).
#pragma once
#include "safety/franka_model.hpp"
#include "safety/franka_state.hpp"

namespace fg {

struct FrankaIntegrateOptions {
  int substeps = 1;       // RK4 substeps per call (>= 1); 1 suffices at 1 ms
  bool friction = true;   // include joint friction tau_f(dq)
};

// Advances (q, dq) by dt seconds (dt > 0) under constant tau (N m). `scratch` provides the
// KDL solvers; its published quantities are not changed. If ddq0 is given it must be the
// joint acceleration at the initial (q, dq) under tau (saves the first stage).
// Throws std::invalid_argument for dt <= 0, a non-finite dt or substeps < 1.
void franka_integrate(const FrankaModel& model, FrankaState& scratch, Vector7d& q, Vector7d& dq,
                      const Vector7d& tau, double dt, const FrankaIntegrateOptions& opt = {},
                      const Vector7d* ddq0 = nullptr);

}  // namespace fg
