// One control period of the simulated Franka: integrates the rigid-body dynamics
//   M(q) ddq + C(q,dq) dq + g(q) + tau_f(dq) = tau
// over dt with the commanded torque tau held constant (zero-order hold: the real Franka applies
// each 1 kHz torque command for the whole millisecond). Joint friction tau_f is the Gaz et al.
// model (FrankaModel::friction) and, unlike tau, is re-evaluated inside the step.
//
// Integrator: classical fourth-order Runge-Kutta with `substeps` equal substeps.
// Why: the arm is stiff only mildly (joint 7, 0.005 kg m^2, against friction slopes of about
// 1.5 N m s/rad) and smooth within one ZOH period, so a fourth-order method at 1 ms is accurate
// to about 1e-9 relative energy per 2 s on the unforced arm (franka_integrate_test), while a
// semi-implicit (symplectic) Euler step keeps energy bounded but only to O(dt), about 1e-3 at
// 1 ms with gravity swinging the arm. Each RK4 stage costs one CRBA mass matrix, one RNE pass
// and a 7x7 Cholesky solve.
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
