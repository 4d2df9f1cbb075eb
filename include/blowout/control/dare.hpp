#pragma once
// The discrete algebraic Riccati equation
//   P = A' P A - A' P B (R + B' P B)^-1 B' P A + Q
// for small dense systems (n states, m inputs), row-major arrays. Solved by the
// structured doubling algorithm (quadratic convergence); the LQR gain follows as
// K = (R + B' P B)^-1 B' P A.
#include <vector>

namespace blowout {

struct DareSolution {
  std::vector<double> P;  // n x n, row-major
  std::vector<double> K;  // m x n, row-major
  int iterations = 0;
  bool converged = false;
};

DareSolution solve_dare(int n, int m, const std::vector<double>& A, const std::vector<double>& B,
                        const std::vector<double>& Q, const std::vector<double>& R);

// The zero-order-hold discretisation of dx/dt = Ac x + Bc u over Ts: A = exp(Ac Ts),
// B = integral of exp(Ac s) Bc ds over [0, Ts] (row-major, n x n and n x m).
void zoh_discretise(int n, int m, const std::vector<double>& Ac, const std::vector<double>& Bc,
                    double Ts, std::vector<double>& A, std::vector<double>& B);

}  // namespace blowout
