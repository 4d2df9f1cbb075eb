// Brush tyre model, docs/model.md.
#include <gtest/gtest.h>

#include <cmath>

#include "blowout/tyre.hpp"

using namespace blowout;

namespace {

const TyreState kTyre{4.0e6, 2.5e6, 0.10, 0.9, 0.9, 0.30};
constexpr double kFz = 4000.0;

// Slip at which the dimensionless slip phi reaches 1/2 (pure longitudinal).
double sx_half() {
  return 0.5 * kTyre.mu_x * kFz / (2 * kTyre.ktx * kTyre.a * kTyre.a);
}

}  // namespace

TEST(Brush, LinearBranchIsTwoKASquaredTimesSlip) {
  const double sx = 0.3 * sx_half(), sy = 0.01;
  const TyreForce f = brush_force(kTyre, sx, 0.0, kFz);
  EXPECT_DOUBLE_EQ(f.Fx, -2 * kTyre.ktx * kTyre.a * kTyre.a * sx);
  EXPECT_DOUBLE_EQ(f.Fy, 0.0);
  const TyreForce g = brush_force(kTyre, 0.0, sy, kFz);
  EXPECT_DOUBLE_EQ(g.Fy, -2 * kTyre.kty * kTyre.a * kTyre.a * sy);
  // In the linear range the force does not depend on the load.
  EXPECT_DOUBLE_EQ(brush_force(kTyre, 0.0, sy, 2 * kFz).Fy, g.Fy);
}

TEST(Brush, ValueAndSlopeContinuousAtPhiHalf) {
  const double s0 = sx_half(), h = 1e-7 * s0;
  const double below = brush_force(kTyre, s0 - h, 0.0, kFz).Fx;
  const double at = brush_force(kTyre, s0, 0.0, kFz).Fx;
  const double above = brush_force(kTyre, s0 + h, 0.0, kFz).Fx;
  EXPECT_NEAR(below, at, 1e-5 * std::abs(at));
  EXPECT_NEAR(above, at, 1e-5 * std::abs(at));
  const double slope_lin = -2 * kTyre.ktx * kTyre.a * kTyre.a;
  EXPECT_NEAR((at - below) / h, slope_lin, 1e-5 * std::abs(slope_lin));
  EXPECT_NEAR((above - at) / h, slope_lin, 1e-5 * std::abs(slope_lin));
  // Past phi = 1/2 the force grows more slowly than linearly.
  EXPECT_GT(brush_force(kTyre, 2 * s0, 0.0, kFz).Fx, 2 * at);
}

TEST(Brush, ForceMagnitudeTendsToMuFz) {
  for (double s : {10.0, 100.0, 1e4}) {
    const TyreForce f = brush_force(kTyre, s, 0.5 * s, kFz);
    const double mag = std::hypot(f.Fx, f.Fy);
    EXPECT_LT(mag, kTyre.mu_x * kFz);
    EXPECT_GT(mag, kTyre.mu_x * kFz * (1 - 1.0 / s));
  }
  const TyreForce f = brush_force(kTyre, 1e6, 0.0, kFz);
  EXPECT_NEAR(-f.Fx, kTyre.mu_x * kFz, 1e-3);
}

TEST(Brush, ForcesOpposeSlip) {
  for (double sx : {-0.5, -0.01, 0.01, 0.5})
    for (double sy : {-0.3, -0.02, 0.02, 0.3}) {
      const TyreForce f = brush_force(kTyre, sx, sy, kFz);
      EXPECT_LT(f.Fx * sx, 0.0);
      EXPECT_LT(f.Fy * sy, 0.0);
    }
}

TEST(Brush, CombinedSlipSharesTheFrictionCircle) {
  // With equal friction the combined force points against the slip in phi space.
  const TyreForce f = brush_force(kTyre, 0.2, 0.2, kFz);
  const double phix = 2 * kTyre.ktx * kTyre.a * kTyre.a * 0.2;
  const double phiy = 2 * kTyre.kty * kTyre.a * kTyre.a * 0.2;
  EXPECT_NEAR(f.Fx / f.Fy, phix / phiy, 1e-12);
}

TEST(Brush, NoLoadNoForce) {
  for (double fz : {0.0, -100.0}) {
    const TyreForce f = brush_force(kTyre, 0.1, 0.1, fz);
    EXPECT_EQ(f.Fx, 0.0);
    EXPECT_EQ(f.Fy, 0.0);
  }
}
