// The LQR baseline's algebra (docs/controller.md): the discrete algebraic Riccati
// equation by the structured doubling algorithm, the zero-order-hold discretisation of
// the linear bicycle model, and the gains at a speed.
#include <Eigen/Dense>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "blowout/control/dare.hpp"
#include "blowout/control/laws.hpp"

namespace blowout {

namespace {

using Mat = Eigen::MatrixXd;

Mat from(const std::vector<double>& v, int rows, int cols) {
  Mat M(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) M(i, j) = v[static_cast<std::size_t>(i * cols + j)];
  return M;
}

std::vector<double> to(const Mat& M) {
  std::vector<double> v(static_cast<std::size_t>(M.rows() * M.cols()));
  for (int i = 0; i < M.rows(); ++i)
    for (int j = 0; j < M.cols(); ++j) v[static_cast<std::size_t>(i * M.cols() + j)] = M(i, j);
  return v;
}

}  // namespace

DareSolution solve_dare(int n, int m, const std::vector<double>& A_, const std::vector<double>& B_,
                        const std::vector<double>& Q_, const std::vector<double>& R_) {
  const Mat A = from(A_, n, n), B = from(B_, n, m), Q = from(Q_, n, n), R = from(R_, m, m);
  // Structured doubling: A_k+1 = A_k W^-1 A_k, G_k+1 = G_k + A_k W^-1 G_k A_k',
  // H_k+1 = H_k + A_k' H_k W^-1 A_k, W = I + G_k H_k; H_k converges quadratically to P.
  Mat Ak = A, Gk = B * R.ldlt().solve(B.transpose()), Hk = Q;
  const Mat I = Mat::Identity(n, n);
  DareSolution out;
  for (int k = 0; k < 100; ++k) {
    const Eigen::PartialPivLU<Mat> W(I + Gk * Hk);
    const Mat WA = W.solve(Ak), WG = W.solve(Gk);
    const Mat H1 = Hk + Ak.transpose() * Hk * WA;
    const Mat G1 = Gk + Ak * WG * Ak.transpose();
    const Mat A1 = Ak * WA;
    const double change = (H1 - Hk).norm(), size = H1.norm();
    Ak = A1;
    Gk = G1;
    Hk = 0.5 * (H1 + H1.transpose());  // symmetric, as P is
    out.iterations = k + 1;
    if (!std::isfinite(change)) break;
    if (change <= 1e-13 * size) {
      out.converged = true;
      break;
    }
  }
  const Mat S = R + B.transpose() * Hk * B;
  const Mat K = S.ldlt().solve(B.transpose() * Hk * A);
  out.P = to(Hk);
  out.K = to(K);
  return out;
}

void zoh_discretise(int n, int m, const std::vector<double>& Ac, const std::vector<double>& Bc,
                    double Ts, std::vector<double>& A, std::vector<double>& B) {
  // exp([[Ac, Bc], [0, 0]] Ts) = [[A, B], [0, I]].
  Mat M = Mat::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = from(Ac, n, n) * Ts;
  M.topRightCorner(n, m) = from(Bc, n, m) * Ts;
  const Mat E = M.exp();
  A = to(E.topLeftCorner(n, n));
  B = to(E.topRightCorner(n, m));
}

std::array<double, 3> lqr_gains(const NominalCar& car, double v, double Ts, double q_vy, double q_e,
                                double q_E, double r_M) {
  // The linear bicycle model at speed v; states (vy, e = r - r_d, E), input the yaw
  // moment M (r_d constant over a sample, so de/dt = dr/dt).
  const double Cf = car.Cf, Cr = car.Cr, a = car.lf, b = car.lr;
  const double a11 = -(Cf + Cr) / (car.m * v), a12 = -(a * Cf - b * Cr) / (car.m * v) - v;
  const double a21 = -(a * Cf - b * Cr) / (car.Iz * v),
               a22 = -(a * a * Cf + b * b * Cr) / (car.Iz * v);
  const std::vector<double> Ac = {a11, a12, 0.0, a21, a22, 0.0, 0.0, 1.0, 0.0};
  const std::vector<double> Bc = {0.0, 1.0 / car.Iz, 0.0};
  std::vector<double> A, B;
  zoh_discretise(3, 1, Ac, Bc, Ts, A, B);
  const std::vector<double> Q = {q_vy, 0, 0, 0, q_e, 0, 0, 0, q_E};
  const DareSolution s = solve_dare(3, 1, A, B, Q, {r_M});
  return {s.K[0], s.K[1], s.K[2]};
}

}  // namespace blowout
