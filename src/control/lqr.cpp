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

namespace {

// The structured doubling algorithm, for dynamic or fixed-size matrices (the LQR uses the
// fixed 3 x 3 instance, the public solve_dare the dynamic one: the same code):
// A_k+1 = A_k W^-1 A_k, G_k+1 = G_k + A_k W^-1 G_k A_k', H_k+1 = H_k + A_k' H_k W^-1 A_k,
// W = I + G_k H_k, from A_0 = A, G_0 = B R^-1 B', H_0 = Q; H_k converges quadratically to
// P. Returns the iterations taken (negative if it did not converge).
template <class MatN, class MatB, class MatM>
int sda(const MatN& A, const MatB& B, const MatN& Q, const MatM& R, MatN& P) {
  MatN Ak = A, Gk = B * R.ldlt().solve(B.transpose()), Hk = Q;
  const MatN I = MatN::Identity(A.rows(), A.cols());
  for (int k = 0; k < 100; ++k) {
    const Eigen::PartialPivLU<MatN> W(I + Gk * Hk);
    const MatN WA = W.solve(Ak), WG = W.solve(Gk);
    const MatN H1 = Hk + Ak.transpose() * Hk * WA;
    Gk = Gk + Ak * WG * Ak.transpose();
    Ak = Ak * WA;
    const double change = (H1 - Hk).norm(), size = H1.norm();
    Hk = 0.5 * (H1 + H1.transpose());  // symmetric, as P is
    if (!std::isfinite(change)) break;
    if (change <= 1e-13 * size) {
      P = Hk;
      return k + 1;
    }
  }
  P = Hk;
  return -100;
}

}  // namespace

DareSolution solve_dare(int n, int m, const std::vector<double>& A_, const std::vector<double>& B_,
                        const std::vector<double>& Q_, const std::vector<double>& R_) {
  const Mat A = from(A_, n, n), B = from(B_, n, m), Q = from(Q_, n, n), R = from(R_, m, m);
  Mat P;
  const int it = sda(A, B, Q, R, P);
  DareSolution out;
  out.iterations = it < 0 ? -it : it;
  out.converged = it > 0;
  const Mat S = R + B.transpose() * P * B;
  out.P = to(P);
  out.K = to(S.ldlt().solve(B.transpose() * P * A));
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
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();  // [[Ac, Bc], [0, 0]] Ts
  M(0, 0) = -(Cf + Cr) / (car.m * v);
  M(0, 1) = -(a * Cf - b * Cr) / (car.m * v) - v;
  M(1, 0) = -(a * Cf - b * Cr) / (car.Iz * v);
  M(1, 1) = -(a * a * Cf + b * b * Cr) / (car.Iz * v);
  M(2, 1) = 1.0;
  M(1, 3) = 1.0 / car.Iz;
  M *= Ts;
  const Eigen::Matrix4d E = M.exp();  // zero-order hold: [[A, B], [0, 1]]
  const Eigen::Matrix3d A = E.topLeftCorner<3, 3>();
  const Eigen::Vector3d B = E.topRightCorner<3, 1>();
  const Eigen::Matrix3d Q = Eigen::Vector3d(q_vy, q_e, q_E).asDiagonal();
  const Eigen::Matrix<double, 1, 1> R(r_M);
  Eigen::Matrix3d P;
  sda(A, B, Q, R, P);
  const double S = r_M + B.dot(P * B);
  const Eigen::RowVector3d K = (B.transpose() * P * A) / S;
  return {K(0), K(1), K(2)};
}

}  // namespace blowout
