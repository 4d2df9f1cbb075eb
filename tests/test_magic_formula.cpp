// The Magic Formula tyre (include/blowout/magic_formula.hpp): the formula's defining
// properties, agreement with CommonRoad's implementation, mirroring, and the exact
// derivatives against finite differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "blowout/magic_formula.hpp"
#include "blowout/tir.hpp"
#include "blowout/tyre_files.hpp"

using namespace blowout;

namespace {

// The PAC2002 set of data/tyres/pac2002_commonroad.tir, only its *1 coefficients
// non-zero, PVX1 = PHY1 = PVY1 = 0; `combined`: with the load-independent combined-slip
// coefficients RBX2, RBY2, RBY3, RVY4, RVY5, RVY6 as well.
MagicFormulaCoeffs commonroad_ones(bool combined) {
  MagicFormulaCoeffs c;
  c.FNOMIN = 4850.0;
  c.UNLOADED_RADIUS = 0.344;
  c.PCX1 = 1.6411;
  c.PDX1 = 1.1739;
  c.PEX1 = 0.46403;
  c.PKX1 = 22.303;
  c.PHX1 = 0.0012297;
  c.RBX1 = 13.276;
  c.RCX1 = 1.2568;
  c.REX1 = 0.65225;
  c.RHX1 = 0.0050722;
  c.PCY1 = 1.3507;
  c.PDY1 = 1.0489;
  c.PEY1 = -0.0074722;
  c.PKY1 = -21.92;
  c.PKY2 = 1.0;
  c.RBY1 = 7.1433;
  c.RCY1 = 1.0719;
  c.REY1 = -0.27572;
  c.RHY1 = 5.7448e-06;
  c.RVY1 = -0.027825;
  if (combined) {
    c.RBX2 = -13.778;
    c.RBY2 = 9.1916;
    c.RBY3 = -0.027856;
    c.RVY4 = 12.12;
    c.RVY5 = 1.9;
    c.RVY6 = -10.704;
  }
  return c;
}

// Every term of the formula in use: the CommonRoad set with its shifts, the load
// dependence of Project Chrono's sedan tyre (LFZO 0.81, PKY2 2.0012, ...), load-dependent
// combined-slip weights and scaling factors other than 1.
MagicFormulaCoeffs everything() {
  MagicFormulaCoeffs c = commonroad_ones(true);
  c.PVX1 = -8.8098e-06;
  c.PHY1 = 0.0026747;
  c.PVY1 = 0.037318;
  c.LFZO = 0.81;
  c.PDX2 = -0.16395;
  c.PEX2 = 0.25022;
  c.PEX3 = 0.067842;
  c.PEX4 = -3.7604e-05;
  c.PKX2 = 0.48896;
  c.PKX3 = 0.21253;
  c.PHX2 = 0.0004318;
  c.PVX2 = 1.862e-05;
  c.PDY2 = -0.18033;
  c.PEY2 = -0.0063208;
  c.PEY3 = 0.2;
  c.PKY2 = 2.0012;
  c.PHY2 = 8.9094e-05;
  c.PVY2 = -0.010049;
  c.REX2 = 0.1;
  c.REY2 = 0.05;
  c.RHY2 = 0.002;
  c.RVY2 = 0.01;
  c.LMUX = 0.9;
  c.LMUY = 0.95;
  c.LKX = 0.8;
  c.LKY = 1.1;
  c.LCX = 1.02;
  c.LEY = 0.9;
  c.LHX = 1.1;
  c.LVY = 0.9;
  c.LXAL = 1.05;
  c.LYKA = 0.95;
  c.LVYKA = 1.1;
  return c;
}

// No shifts: the pure-slip curves pass through the origin.
MagicFormulaCoeffs no_shifts(MagicFormulaCoeffs c) {
  c.PHX1 = c.PHX2 = c.PVX1 = c.PVX2 = 0.0;
  c.PHY1 = c.PHY2 = c.PVY1 = c.PVY2 = 0.0;
  c.RHX1 = c.RHY1 = c.RHY2 = 0.0;
  c.RVY1 = c.RVY2 = 0.0;
  return c;
}

// everything() with curvatures that do not depend on the load (PEX2, PEX3, PEY2, REX2,
// REY2 zero), its sign-dependent ones kept: every shape has a table, and the forces
// still take the general load stage (PDY2, PKX2 ... are not zero).
MagicFormulaCoeffs fixed_curvatures() {
  MagicFormulaCoeffs c = everything();
  c.PEX2 = c.PEX3 = c.PEY2 = c.REX2 = c.REY2 = 0.0;
  c.PEX4 = 0.3;
  return c;
}

// c with its shape tables attached, as the simulation evaluates it (mf_shapes.hpp). The
// tables live as long as the test program.
MagicFormulaCoeffs tabulated(MagicFormulaCoeffs c) {
  static std::vector<std::shared_ptr<const MfShapes>> keep;
  keep.push_back(mf_shapes_for(c));
  c.shapes = keep.back().get();
  return c;
}

// Each set evaluated both ways: by the formula and from its tables.
std::vector<MagicFormulaCoeffs> both_ways(std::initializer_list<MagicFormulaCoeffs> sets) {
  std::vector<MagicFormulaCoeffs> out;
  for (const MagicFormulaCoeffs& c : sets) {
    out.push_back(c);
    out.push_back(tabulated(c));
  }
  return out;
}

double dfz_of(const MagicFormulaCoeffs& c, double Fz) {
  const double Fz0 = c.FNOMIN * c.LFZO;
  return (Fz - Fz0) / Fz0;
}

// Golden-section search for the maximum of f on [a, b] (f unimodal there).
template <class F>
double maximum(F f, double a, double b) {
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < 200 && b - a > 1e-12; ++i) {
    if (f1 < f2) {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = f(x2);
    } else {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = f(x1);
    }
  }
  return std::max(f1, f2);
}

}  // namespace

TEST(MagicFormula, PureLongitudinalPeakIsDx) {
  const MagicFormulaCoeffs c = no_shifts(everything());
  for (double Fz : {2000.0, 3928.5, 6500.0}) {
    const double mux = (c.PDX1 + c.PDX2 * dfz_of(c, Fz)) * c.LMUX;
    // kappa = -sx > 0: driving; alpha = 0, so Gxa = 1 (RHX1 = 0).
    const double drive = maximum([&](double k) { return mf_force(c, -k, 0.0, Fz).Fx; }, 0.0, 1.0);
    const double brake = maximum([&](double k) { return -mf_force(c, k, 0.0, Fz).Fx; }, 0.0, 1.0);
    EXPECT_NEAR(drive, mux * Fz, 1e-9 * mux * Fz) << Fz;
    EXPECT_NEAR(brake, mux * Fz, 1e-9 * mux * Fz) << Fz;
  }
}

TEST(MagicFormula, PureLateralPeakIsDy) {
  const MagicFormulaCoeffs c = no_shifts(everything());
  for (double Fz : {2000.0, 3928.5, 6500.0}) {
    const double muy = (c.PDY1 + c.PDY2 * dfz_of(c, Fz)) * c.LMUY;
    // PKY1 < 0: a positive alpha gives a negative Fy.
    const double right =
        maximum([&](double a) { return -mf_force(c, 0.0, std::tan(a), Fz).Fy; }, 0.0, 1.0);
    const double left =
        maximum([&](double a) { return mf_force(c, 0.0, -std::tan(a), Fz).Fy; }, 0.0, 1.0);
    EXPECT_NEAR(right, muy * Fz, 1e-9 * muy * Fz) << Fz;
    EXPECT_NEAR(left, muy * Fz, 1e-9 * muy * Fz) << Fz;
  }
}

TEST(MagicFormula, SlopesAtZeroSlipAreKxAndKy) {
  const MagicFormulaCoeffs c = no_shifts(everything());
  for (double Fz : {2000.0, 3928.5, 6500.0}) {
    const double dfz = dfz_of(c, Fz), Fz0 = c.FNOMIN * c.LFZO;
    const double Kx = Fz * (c.PKX1 + c.PKX2 * dfz) * std::exp(c.PKX3 * dfz) * c.LKX;
    const double Ky = c.PKY1 * Fz0 * std::sin(2.0 * std::atan(Fz / (c.PKY2 * Fz0))) * c.LKY;
    const MfSlipDerivatives d = mf_slip_derivatives(c, 0.0, 0.0, Fz, false);
    EXPECT_NEAR(d.Fx_sx, -Kx, 1e-9 * std::abs(Kx)) << Fz;  // dFx/dsx = -dFx/dkappa
    EXPECT_NEAR(d.Fy_sy, Ky, 1e-9 * std::abs(Ky)) << Fz;   // dalpha/dsy = 1 at sy = 0
    EXPECT_NEAR(mf_cornering_stiffness(c, Fz), std::abs(Ky), 1e-9 * std::abs(Ky));
  }
  // PKY2 = 1: Ky = PKY1 Fz at the nominal load.
  const MagicFormulaCoeffs one = commonroad_ones(true);
  EXPECT_NEAR(mf_cornering_stiffness(one, 4850.0), 21.92 * 4850.0, 1e-9 * 21.92 * 4850.0);
  EXPECT_DOUBLE_EQ(mf_friction(one), 1.0489);
  EXPECT_DOUBLE_EQ(mf_friction(everything()), 1.0489 * 0.95);
  EXPECT_EQ(mf_cornering_stiffness(one, 0.0), 0.0);
}

TEST(MagicFormula, CombinedSlipReducesBothForces) {
  for (const MagicFormulaCoeffs& c : {no_shifts(commonroad_ones(true)), no_shifts(everything()),
                                      no_shifts(commonroad_ones(false))}) {
    for (double Fz : {2500.0, 4850.0, 7000.0})
      for (double kappa : {-0.5, -0.2, -0.08, -0.02, 0.02, 0.06, 0.15, 0.4})
        for (double alpha : {-0.3, -0.1, -0.03, 0.03, 0.1, 0.3}) {
          const double sy = std::tan(alpha);
          const TyreForce both = mf_force(c, -kappa, sy, Fz);
          const TyreForce pure_x = mf_force(c, -kappa, 0.0, Fz);
          const TyreForce pure_y = mf_force(c, 0.0, sy, Fz);
          EXPECT_LT(std::abs(both.Fx), std::abs(pure_x.Fx)) << kappa << " " << alpha << " " << Fz;
          EXPECT_LT(std::abs(both.Fy), std::abs(pure_y.Fy)) << kappa << " " << alpha << " " << Fz;
        }
  }
}

namespace {
struct Reference {
  double kappa, alpha, Fx, Fy;
};
// Reference values from CommonRoad's formulas v3.0.2 (PYTHON/vehiclemodels/utils/
// tire_model.py: formula_longitudinal(-kappa, 0, Fz), formula_lateral(alpha, 0, Fz),
// formula_longitudinal_comb(kappa, alpha, F0x), formula_lateral_comb(kappa, alpha, 0,
// mu_y, Fz, F0y)), evaluated with /usr/bin/python3 at Fz = 4850 N for the coefficients of
// commonroad_ones(false) (first table) and commonroad_ones(true) (second), the other
// CommonRoad coefficients 0; kappa and alpha in the ISO-W convention.
constexpr Reference kCommonRoadOnes[] = {
    {-0.4, -0.2, -1341.1883897875164, 1012.0450847033221},
    {-0.4, -0.04, -4347.77946264328, 695.021895066952},
    {-0.4, 0.0, -5008.395372605758, 0.0},
    {-0.4, 0.01, -4874.792461639415, -210.13090189197996},
    {-0.4, 0.12, -2165.481646874256, -1014.0117756350033},
    {-0.1, -0.2, -1467.308881105224, 3912.4240625185344},
    {-0.1, -0.04, -4756.628872722414, 2686.8569664900906},
    {-0.1, 0.0, -5479.366706622782, 0.0},
    {-0.1, 0.01, -5333.200262523542, -812.3365344755429},
    {-0.1, 0.12, -2369.1156861508175, -3920.027013257535},
    {-0.02, -0.2, -520.9850327940575, 4985.533145147363},
    {-0.02, -0.04, -1688.8962379739964, 3423.814558098656},
    {-0.02, 0.0, -1945.512686592825, 0.0},
    {-0.02, 0.01, -1893.614595704781, -1035.146153107675},
    {-0.02, 0.12, -841.1819960583248, -4995.221451502838},
    {0.0, -0.2, 35.6133579984234, 5043.951426663293},
    {0.0, -0.04, 115.44912532820172, 3463.933309070762},
    {0.0, 0.0, 132.99084510455268, 0.0},
    {0.0, 0.01, 129.44320904230665, -1047.2755397994945},
    {0.0, 0.12, 57.5012978910192, -5053.753256325424},
    {0.03, -0.2, 809.1749113360448, 4914.293343553961},
    {0.03, -0.04, 2623.1319089709873, 3374.8906290603018},
    {0.03, 0.0, 3021.699197833186, 0.0},
    {0.03, 0.01, 2941.0929799009273, -1020.3546344434488},
    {0.03, 0.12, 1306.4931317269431, -4923.843210749079},
    {0.15, -0.2, 1524.6183881871425, 3086.465116780275},
    {0.15, -0.04, 4942.411198160267, 2119.629715065031},
    {0.15, 0.0, 5693.377409564277, 0.0},
    {0.15, 0.01, 5541.502060563614, -640.8426941150535},
    {0.15, 0.12, 2461.6475681163083, -3092.4629947877575},
};
constexpr Reference kCommonRoadCombined[] = {
    {-0.4, -0.2, -4336.7118869938795, 2228.091524168291},
    {-0.4, -0.04, -4982.081696729347, 630.5789977236122},
    {-0.4, 0.0, -5008.395372605758, -79.1084636655301},
    {-0.4, 0.01, -5003.926287750742, -307.8913894299879},
    {-0.4, 0.12, -4694.94099759239, -2070.4768981712064},
    {-0.1, -0.2, -2550.533089846126, 4601.272212184279},
    {-0.1, -0.04, -5191.386264890831, 2566.7933719304415},
    {-0.1, 0.0, -5479.366706622782, -141.53657588947476},
    {-0.1, 0.01, -5427.276973454434, -972.6623333980739},
    {-0.1, 0.12, -3493.3512086609117, -4663.348809849124},
    {-0.02, -0.2, -546.2019201203392, 5006.080436059304},
    {-0.02, -0.04, -1703.557502601331, 3374.6192450410454},
    {-0.02, 0.0, -1945.512686592825, -55.214030780729075},
    {-0.02, 0.01, -1897.1116079373107, -1091.255307594557},
    {-0.02, 0.12, -868.4459500549331, -5064.319081072089},
    {0.0, -0.2, 35.6133579984234, 5043.951426663293},
    {0.0, -0.04, 115.44912532820172, 3463.933309070762},
    {0.0, 0.0, 132.99084510455268, 0.0},
    {0.0, 0.01, 129.44320904230665, -1047.2755397994945},
    {0.0, 0.12, 57.5012978910192, -5053.753256325424},
    {0.03, -0.2, 893.9684913678881, 5036.291699633291},
    {0.03, -0.04, 2670.934668648449, 3446.8612467198705},
    {0.03, 0.0, 3021.699197833186, 78.79606785522721},
    {0.03, 0.01, 2952.364190337029, -944.9703887346957},
    {0.03, 0.12, 1397.980425369148, -4962.693549071803},
    {0.15, -0.2, 3312.346541846612, 4300.02229697804},
    {0.15, -0.04, 5522.446623741202, 2248.744732365457},
    {0.15, 0.0, 5693.377409564277, 132.70651941356874},
    {0.15, 0.01, 5663.383162238543, -535.9107070695308},
    {0.15, 0.12, 4233.655444002581, -4035.182816358649},
};
}  // namespace

TEST(MagicFormula, AgreesWithCommonRoad) {
  const auto check = [](const MagicFormulaCoeffs& c, const auto& table) {
    for (const Reference& r : table) {
      const TyreForce f = mf_force(c, -r.kappa, std::tan(r.alpha), 4850.0);
      EXPECT_NEAR(f.Fx, r.Fx, 1e-9 * 5000.0) << r.kappa << " " << r.alpha;
      EXPECT_NEAR(f.Fy, r.Fy, 1e-9 * 5000.0) << r.kappa << " " << r.alpha;
    }
  };
  check(commonroad_ones(false), kCommonRoadOnes);
  check(commonroad_ones(true), kCommonRoadCombined);
  check(tabulated(commonroad_ones(false)), kCommonRoadOnes);
  check(tabulated(commonroad_ones(true)), kCommonRoadCombined);
}

namespace {
struct FullReference {
  double Fz, sx, sy;
  bool mirrored;
  double Fx, Fy;
};
#include "mf_full_reference.inc"
}  // namespace

// Every term and scaling factor of the formula: a set with every coefficient the model
// reads non-zero, every scaling factor other than 1, load dependences of both signs and
// curvatures at their clamp on one side, read from its .tir text, against the formula
// evaluated independently (tools/mf_reference.py), mirrored and not, with the shape tables
// and without. A term dropped, a factor left out or a sign flipped moves some row by far
// more than the tolerance (tried: LHX, LMUX in SVx, LVYKA, RVY2, PEX4's sign, REX2's sign).
TEST(MagicFormula, FullFormulaAgainstAnIndependentEvaluation) {
  const MagicFormulaCoeffs c = parse_tir(kFullTir, "full.tir");
  for (const MagicFormulaCoeffs& set : {c, tabulated(c)}) {
    for (const FullReference& r : kFullReference) {
      const TyreForce f = mf_force(set, r.sx, r.sy, r.Fz, r.mirrored);
      const double tol = 1e-11 * std::max(r.Fz, 1.0);
      EXPECT_NEAR(f.Fx, r.Fx, tol) << r.Fz << " " << r.sx << " " << r.sy << " " << r.mirrored;
      EXPECT_NEAR(f.Fy, r.Fy, tol) << r.Fz << " " << r.sx << " " << r.sy << " " << r.mirrored;
    }
  }
}

TEST(MagicFormula, MirroredTyre) {
  for (const MagicFormulaCoeffs& c : both_ways({everything(), fixed_curvatures()}))
    for (double Fz : {1500.0, 4000.0, 7000.0})
      for (double sx : {-0.3, -0.02, 0.0, 0.05, 0.4})
        for (double sy : {-0.2, -0.01, 0.0, 0.03, 0.25}) {
          // Mirrored: Fx_m(kappa, alpha) = Fx(kappa, -alpha), Fy_m = -Fy(kappa, -alpha).
          const TyreForce m = mf_force(c, sx, sy, Fz, true);
          const TyreForce u = mf_force(c, sx, -sy, Fz, false);
          EXPECT_EQ(m.Fx, u.Fx);
          EXPECT_EQ(m.Fy, -u.Fy);
          EXPECT_EQ(m.dFx_dFz, u.dFx_dFz);
          EXPECT_EQ(m.dFy_dFz, -u.dFy_dFz);
          const MfSlipDerivatives dm = mf_slip_derivatives(c, sx, sy, Fz, true);
          const MfSlipDerivatives du = mf_slip_derivatives(c, sx, -sy, Fz, false);
          EXPECT_EQ(dm.Fx_sx, du.Fx_sx);
          EXPECT_EQ(dm.Fx_sy, -du.Fx_sy);
          EXPECT_EQ(dm.Fy_sx, -du.Fy_sx);
          EXPECT_EQ(dm.Fy_sy, du.Fy_sy);
        }
  // Running straight, the shifts of a left and a (mirrored) right tyre cancel.
  for (const MagicFormulaCoeffs& c : both_ways({everything(), fixed_curvatures()}))
    for (double sx : {-0.1, 0.0, 0.1}) {
      const TyreForce left = mf_force(c, sx, 0.0, 4000.0, false);
      const TyreForce right = mf_force(c, sx, 0.0, 4000.0, true);
      EXPECT_NE(left.Fy, 0.0);
      EXPECT_EQ(left.Fy + right.Fy, 0.0);
      EXPECT_EQ(left.Fx, right.Fx);
    }
}

TEST(MagicFormula, LoadDerivativesMatchFiniteDifferences) {
  for (const MagicFormulaCoeffs& c :
       both_ways({everything(), fixed_curvatures(), commonroad_ones(true)}))
    for (bool mirrored : {false, true})
      for (double Fz : {1200.0, 3928.5, 4850.0, 8000.0})
        for (double sx : {-0.25, -0.03, 0.04, 0.3})
          for (double sy : {-0.15, -0.02, 0.03, 0.2}) {
            const double h = 1e-3 * Fz;
            const TyreForce f = mf_force(c, sx, sy, Fz, mirrored);
            const TyreForce p = mf_force(c, sx, sy, Fz + h, mirrored);
            const TyreForce m = mf_force(c, sx, sy, Fz - h, mirrored);
            const double fdx = (p.Fx - m.Fx) / (2 * h), fdy = (p.Fy - m.Fy) / (2 * h);
            EXPECT_NEAR(f.dFx_dFz, fdx, 1e-6 * std::max(1.0, std::abs(fdx)))
                << sx << " " << sy << " " << Fz << " " << mirrored;
            EXPECT_NEAR(f.dFy_dFz, fdy, 1e-6 * std::max(1.0, std::abs(fdy)))
                << sx << " " << sy << " " << Fz << " " << mirrored;
          }
}

TEST(MagicFormula, SlipDerivativesMatchFiniteDifferences) {
  for (const MagicFormulaCoeffs& c :
       both_ways({everything(), fixed_curvatures(), commonroad_ones(true)}))
    for (bool mirrored : {false, true})
      for (double Fz : {1200.0, 4850.0, 8000.0})
        for (double sx : {-0.25, -0.03, 0.04, 0.3})
          for (double sy : {-0.15, -0.02, 0.03, 0.2}) {
            const double h = 1e-6;
            const MfSlipDerivatives d = mf_slip_derivatives(c, sx, sy, Fz, mirrored);
            const TyreForce xp = mf_force(c, sx + h, sy, Fz, mirrored);
            const TyreForce xm = mf_force(c, sx - h, sy, Fz, mirrored);
            const TyreForce yp = mf_force(c, sx, sy + h, Fz, mirrored);
            const TyreForce ym = mf_force(c, sx, sy - h, Fz, mirrored);
            const double fd[4] = {(xp.Fx - xm.Fx) / (2 * h), (yp.Fx - ym.Fx) / (2 * h),
                                  (xp.Fy - xm.Fy) / (2 * h), (yp.Fy - ym.Fy) / (2 * h)};
            const double ad[4] = {d.Fx_sx, d.Fx_sy, d.Fy_sx, d.Fy_sy};
            for (int i = 0; i < 4; ++i)
              EXPECT_NEAR(ad[i], fd[i], 1e-6 * std::max(1e3, std::abs(fd[i])))
                  << i << ": " << sx << " " << sy << " " << Fz << " " << mirrored;
          }
}

// The Jacobian's slopes come from the longitudinal part alone: the same numbers, to the
// bit, as the full derivatives (files with load-dependent weights and without).
TEST(MagicFormula, LongitudinalSlipDerivativesAloneEqualTheFullOnes) {
  // Each way the longitudinal force is formed: load-dependent weight; fixed weight with
  // load-dependent Fx0; Fx proportional to the load; pure slip.
  MagicFormulaCoeffs fixed_weight = everything();
  fixed_weight.REX2 = 0.0;
  for (const MagicFormulaCoeffs& c : both_ways({everything(), fixed_weight, fixed_curvatures(),
                                                commonroad_ones(true), commonroad_ones(false)}))
    for (bool mirrored : {false, true})
      for (double Fz : {-10.0, 0.0, 1200.0, 4850.0, 8000.0})
        for (double sx : {-0.25, -0.03, 0.0, 0.04, 0.3})
          for (double sy : {-0.15, -0.02, 0.0, 0.03, 0.2}) {
            const MfSlipDerivatives d = mf_slip_derivatives(c, sx, sy, Fz, mirrored);
            double Fx_sx = -1.0, Fx_sy = -1.0;
            mf_fx_slip_derivatives(c, sx, sy, Fz, mirrored, Fx_sx, Fx_sy);
            EXPECT_EQ(Fx_sx, d.Fx_sx) << sx << " " << sy << " " << Fz << " " << mirrored;
            EXPECT_EQ(Fx_sy, d.Fx_sy) << sx << " " << sy << " " << Fz << " " << mirrored;
          }
}

TEST(MagicFormula, NoLoadNoForce) {
  for (const MagicFormulaCoeffs& c : both_ways({everything(), commonroad_ones(true)}))
    for (double Fz : {0.0, -1.0, -5000.0}) {
      const TyreForce f = mf_force(c, 0.1, 0.05, Fz);
      EXPECT_EQ(f.Fx, 0.0);
      EXPECT_EQ(f.Fy, 0.0);
      EXPECT_EQ(f.dFx_dFz, 0.0);
      EXPECT_EQ(f.dFy_dFz, 0.0);
      const MfSlipDerivatives d = mf_slip_derivatives(c, 0.1, 0.05, Fz, true);
      EXPECT_EQ(d.Fx_sx, 0.0);
      EXPECT_EQ(d.Fx_sy, 0.0);
      EXPECT_EQ(d.Fy_sx, 0.0);
      EXPECT_EQ(d.Fy_sy, 0.0);
    }
  EXPECT_TRUE(std::isfinite(mf_force(everything(), 0.1, 0.05, 1e-9).Fx));  // a tiny load is fine
  EXPECT_TRUE(std::isfinite(mf_force(tabulated(commonroad_ones(true)), 0.1, 0.05, 1e-9).Fx));
}

// A load below the smallest normal double carries no force, like no load: evaluated, the
// dual numbers' reciprocal of Dx = mux Fz overflowed and Fx was not a number (with any
// load-dependent longitudinal coefficient, as real tyre files have). From the smallest
// normal load on the forces are the formula's, finite and opposing the slip.
TEST(MagicFormula, ASubnormalLoadCarriesNoForce) {
  const double smallest = std::numeric_limits<double>::min();
  for (const MagicFormulaCoeffs& c : both_ways({everything(), commonroad_ones(true)})) {
    for (double Fz : {smallest / 2.0, 1e-310, std::numeric_limits<double>::denorm_min()}) {
      const TyreForce f = mf_force(c, 0.1, 0.05, Fz);
      EXPECT_EQ(f.Fx, 0.0) << Fz;
      EXPECT_EQ(f.Fy, 0.0) << Fz;
      EXPECT_EQ(f.dFx_dFz, 0.0) << Fz;
      EXPECT_EQ(f.dFy_dFz, 0.0) << Fz;
      const MfSlipDerivatives d = mf_slip_derivatives(c, 0.1, 0.05, Fz, true);
      EXPECT_EQ(d.Fx_sx, 0.0) << Fz;
      EXPECT_EQ(d.Fy_sy, 0.0) << Fz;
    }
    for (double Fz : {smallest, 1e-300}) {
      const TyreForce f = mf_force(c, 0.1, 0.05, Fz);
      EXPECT_TRUE(std::isfinite(f.Fx) && std::isfinite(f.Fy)) << Fz;
      EXPECT_LT(f.Fx, 0.0) << Fz;  // braking slip: a force backwards
      EXPECT_LT(f.Fy, 0.0) << Fz;  // sliding to the left: a force to the right
    }
  }
}

// The slip stage holds nothing of a load: one stage, evaluated at every load of the
// reference rows with its slips (as the load loop does), gives the reference forces.
TEST(MagicFormula, OneSlipStageServesEveryLoad) {
  const MagicFormulaCoeffs c = parse_tir(kFullTir, "full.tir");
  for (const MagicFormulaCoeffs& set : {c, tabulated(c)})
    for (const FullReference& r : kFullReference) {
      const MfSlip stage = mf_slip(set, r.sx, r.sy, r.mirrored);
      int loads = 0;
      for (const FullReference& q : kFullReference) {
        if (q.sx != r.sx || q.sy != r.sy || q.mirrored != r.mirrored) continue;
        const TyreForce f = mf_at_load(set, stage, q.Fz);
        EXPECT_NEAR(f.Fx, q.Fx, 1e-11 * std::max(q.Fz, 1.0)) << q.Fz << " " << q.sx;
        EXPECT_NEAR(f.Fy, q.Fy, 1e-11 * std::max(q.Fz, 1.0)) << q.Fz << " " << q.sy;
        ++loads;
      }
      EXPECT_GE(loads, r.Fz > 0.0 ? 3 : 1);
    }
}

TEST(MagicFormula, SignConventions) {
  const MagicFormulaCoeffs c = commonroad_ones(true);
  EXPECT_LT(mf_force(c, 0.1, 0.0, 4000.0).Fx, 0.0);         // braking slip: backward force
  EXPECT_GT(mf_force(c, -0.1, 0.0, 4000.0).Fx, 0.0);        // driving slip: forward force
  EXPECT_LT(mf_force(c, 0.0, 0.05, 4000.0).Fy, 0.0);        // positive sy: negative Fy
  EXPECT_LT(mf_force(c, 0.0, 0.05, 4000.0, true).Fy, 0.0);  // so does a mirrored tyre
}

// The weighting function's shape near zero argument, where it is summed as Taylor series:
// its value agrees with the composition in long double and its derivative with the
// composition of dual numbers (the truncation is below 1e-24, so the difference is
// rounding). The grid reaches beyond the series' bound, where a series would be wrong
// (with the bound at 3e-2 the values are 2.5e-15 off and the slopes 1.2e-12).
TEST(MagicFormula, WeightShapeSeriesIsTheFunction) {
  using D = Dual<1>;
  double worst_series = 0.0, worst_value = 0.0, worst_slope = 0.0;
  int in_series = 0;
  for (double C : {0.6, 1.0719, 1.2568, 2.0, 5.0})
    for (double E : {-3.0, -0.27572, 0.0, 0.65225, 1.0})
      for (int k = 0; k <= 300; ++k)
        for (double sign : {1.0, -1.0}) {
          // |x| from 1e-14 to 0.5, on both sides of the series' bound 1e-3
          const double x = sign * 1e-14 * std::pow(5e13, k / 300.0);
          const long double xl = x;
          const long double ref = std::cos(C * std::atan(xl - E * (xl - std::atan(xl))));
          const double v = mf_detail::weight_shape_formula<double>(C, x, E);
          const double error = static_cast<double>(std::abs(v - ref));  // the values are <= 1
          worst_value = std::max(worst_value, error);
          if (std::abs(x) < mf_detail::kAtanSeriesBound) {
            ++in_series;
            worst_series = std::max(worst_series, error);
          }
          const D xd = D::variable(x, 0);
          const D series = mf_detail::weight_shape_formula<D>(D(C), xd, D(E));
          const D direct = cos(D(C) * atan(xd - D(E) * (xd - atan(xd))));
          EXPECT_EQ(series.v, v);
          const double scale = std::max(std::abs(direct.d[0]), 1e-300);
          worst_slope = std::max(worst_slope, std::abs(series.d[0] - direct.d[0]) / scale);
        }
  EXPECT_GT(in_series, 5000);        // most of the grid is in the series' range
  EXPECT_LT(worst_series, 1.2e-16);  // within 1 ulp of cos near 1
  EXPECT_LT(worst_value, 6e-16);     // libm's composition beyond the bound: 4.3e-16
  EXPECT_LT(worst_slope, 1e-14);     // the slope (about C^2 x) to the last digits
}

// The shape tables (mf_shapes.hpp) against the composition of atan, sin and cos in long
// double, for shapes over the usual files' range and beyond: within the bound their
// build checks (1.6e-14) plus the formula's own rounding, over the whole range, at every segment's
// ends and beyond the table (where the formula answers, to the bit); their slopes against the
// formula's dual numbers; odd and even exactly.
TEST(MagicFormulaShapeTables, WithinTheirBoundOfTheFunction) {
  using D = Dual<1>;
  using Kind = MfShapeTable::Kind;
  const auto reference = [](const MfShapeTable& t, long double x) {
    if (t.kind == Kind::Atan) return std::atan(x);
    const long double y = t.C * std::atan(x - t.E * (x - std::atan(x)));
    return t.kind == Kind::Sine ? std::sin(y) : std::cos(y);
  };
  const auto formula_slope = [](const MfShapeTable& t, double x) {
    const D xd = D::variable(x, 0);
    if (t.kind == Kind::Atan) return atan(xd).d[0];
    const D y = t.C * atan(xd - t.E * (xd - atan(xd)));
    return (t.kind == Kind::Sine ? sin(y) : cos(y)).d[0];
  };
  std::vector<double> xs;
  for (int k = 0; k <= 2000; ++k) xs.push_back(1e-12 * std::pow(2.6e14, k / 2000.0));  // to 260
  for (int k = 0; k < MfShapeTable::kSegments; ++k) {  // each segment's lower end, and 1 ulp off
    const double lo = MfShapeTable::segment_start(k);
    EXPECT_EQ(MfShapeTable::index(lo), k);
    EXPECT_EQ(MfShapeTable::index(lo + 0.5 * MfShapeTable::segment_width(k)), k);
    xs.insert(xs.end(), {lo, std::nextafter(lo, 0.0), std::nextafter(lo, 1e9)});
  }
  xs.insert(xs.end(),
            {0.0, MfShapeTable::kMax, std::nextafter(MfShapeTable::kMax, 0.0), 1e4, 1e300});
  double worst_value = 0.0, worst_slope = 0.0;
  int tables = 0;
  for (double C : {0.6, 1.0719, 1.2568, 1.3507, 1.6411, 1.9})
    for (double E : {-2.0, -1.0, -0.27572, 0.0, 0.46403, 0.65225, 0.9}) {
      MagicFormulaCoeffs c = commonroad_ones(true);
      c.PCX1 = C;
      c.PEX1 = E;
      c.RCX1 = C;
      c.REX1 = E;
      const std::shared_ptr<const MfShapes> sh = mf_shapes_for(c);
      for (const MfShapeTable* t : {sh->fx[0], sh->gxa, sh->atan}) {
        ASSERT_NE(t, nullptr) << C << " " << E;
        ++tables;
        for (double x0 : xs)
          for (double x : {x0, -x0}) {
            const double v = mf_detail::tabulated(
                t, x, [&](double y) { return MfShapeTable::exact(t->kind, t->C, t->E, y); });
            const D vd = mf_detail::tabulated(t, D::variable(x, 0), [&](const D& y) {
              return D(MfShapeTable::exact(t->kind, t->C, t->E, y.v))
                  .chain(MfShapeTable::exact(t->kind, t->C, t->E, y.v), formula_slope(*t, y.v));
            });
            EXPECT_EQ(vd.v, v);
            if (!(std::abs(x) < MfShapeTable::kMax)) {  // beyond the table: the formula
              EXPECT_EQ(v, MfShapeTable::exact(t->kind, t->C, t->E, x)) << x;
              continue;
            }
            worst_value =
                std::max(worst_value, static_cast<double>(std::abs(v - reference(*t, x))));
            const double slope = formula_slope(*t, x);
            worst_slope =
                std::max(worst_slope, std::abs(vd.d[0] - slope) / std::max(1.0, std::abs(slope)));
            // Odd (sine shapes, atan) or even (cosine shapes), to the bit.
            const double mirror = mf_detail::tabulated(t, -x, [](double) { return 0.0; });
            EXPECT_EQ(mirror, t->odd ? -v : v) << x;
          }
        EXPECT_EQ(t->value(0.0), t->kind == Kind::Cosine ? 1.0 : 0.0);
      }
    }
  EXPECT_EQ(tables, 6 * 7 * 3);
  EXPECT_LT(worst_value, 2e-14);
  EXPECT_LT(worst_slope, 5e-11);  // measured: values 1.3e-14, slopes 2.1e-11 (E = -2, C = 2.5)
}

// Where a table cannot be accurate (a shape factor C of 5 with a curvature of -10
// oscillates too fast for its segments) or its curvature depends on the load, there is
// none, and the forces are the formula's to the bit.
TEST(MagicFormulaShapeTables, NoneWhereItWouldBeInaccurateOrTheLoadChangesTheShape) {
  MagicFormulaCoeffs wild = commonroad_ones(true);
  wild.PCX1 = 5.0;
  wild.PEX1 = -10.0;
  wild.PCY1 = 5.0;
  wild.PEY1 = -10.0;
  const MagicFormulaCoeffs wild_t = tabulated(wild);
  EXPECT_EQ(wild_t.shapes->fx[0], nullptr);
  EXPECT_EQ(wild_t.shapes->fy[0], nullptr);
  EXPECT_NE(wild_t.shapes->gxa, nullptr);     // the weights' shapes are the usual ones
  MagicFormulaCoeffs formula_alpha = wild_t;  // the same tables but the slip angle's
  MfShapes no_atan = *wild_t.shapes;
  no_atan.atan = nullptr;
  formula_alpha.shapes = &no_atan;
  for (double sx : {-0.3, 0.05})
    for (double Fz : {2000.0, 6000.0}) {
      const TyreForce a = mf_force(wild_t, sx, 0.0, Fz), b = mf_force(wild, sx, 0.0, Fz);
      EXPECT_EQ(a.Fx, b.Fx);  // Fx0 by the formula; Gxa = 1 at alpha = 0 either way
      // Fy0 by the formula (Gyk = 1 at kappa = 0); the tables' load pass, by hand.
      EXPECT_NEAR(mf_force(formula_alpha, 0.0, 0.1, Fz).Fy, mf_force(wild, 0.0, 0.1, Fz).Fy,
                  1e-14 * Fz);
    }
  const MagicFormulaCoeffs e = tabulated(everything());  // PEX2, PEY2, REX2, REY2 != 0
  EXPECT_EQ(e.shapes->fx[0], nullptr);
  EXPECT_EQ(e.shapes->fx[1], nullptr);
  EXPECT_EQ(e.shapes->fy[0], nullptr);
  EXPECT_EQ(e.shapes->fy[1], nullptr);
  EXPECT_EQ(e.shapes->gxa, nullptr);
  EXPECT_EQ(e.shapes->gyk, nullptr);
  EXPECT_NE(e.shapes->atan, nullptr);
  EXPECT_NE(e.shapes->vyk, nullptr);
  const MagicFormulaCoeffs f = tabulated(fixed_curvatures());  // PEX4 != 0: one table a sign
  EXPECT_NE(f.shapes->fx[0], f.shapes->fx[1]);
  EXPECT_NE(f.shapes->fy[0], f.shapes->fy[1]);  // PEY3 != 0
  for (const MfShapeTable* t : {f.shapes->fx[0], f.shapes->fx[1], f.shapes->fy[0], f.shapes->fy[1],
                                f.shapes->gxa, f.shapes->gyk})
    EXPECT_NE(t, nullptr);
}

// A tyre evaluated from its tables gives the formula's forces and derivatives to within
// rounding: the shipped file (as the simulation runs it), the CommonRoad set and a set
// with every load-independent curvature, both sides, slips from rolling to locked and
// sliding sideways, loads from light to heavy.
TEST(MagicFormulaShapeTables, TheTyreIsTheFormulasTyre) {
  const MagicFormulaCoeffs shipped = *load_tyre_file("builtin:pac2002_commonroad.tir");
  double worst_force = 0.0, worst_load = 0.0, worst_slip = 0.0;
  for (const MagicFormulaCoeffs& c : {shipped, commonroad_ones(true), fixed_curvatures()}) {
    const MagicFormulaCoeffs t = tabulated(c);
    for (bool mirrored : {false, true})
      for (double Fz : {300.0, 2500.0, 4850.0, 9000.0})
        // The largest slips reach beyond the tables (|x| >= 255: the formula answers).
        for (double sx : {-50.0, -2.0, -0.4, -0.05, -0.001, 0.0, 0.002, 0.08, 0.3, 1.0, 50.0})
          for (double sy : {-1e3, -5.0, -0.3, -0.04, -0.0005, 0.0, 0.001, 0.06, 0.5, 20.0, 1e3}) {
            const TyreForce a = mf_force(t, sx, sy, Fz, mirrored);
            const TyreForce b = mf_force(c, sx, sy, Fz, mirrored);
            worst_force =
                std::max({worst_force, std::abs(a.Fx - b.Fx) / Fz, std::abs(a.Fy - b.Fy) / Fz});
            worst_load = std::max(
                {worst_load, std::abs(a.dFx_dFz - b.dFx_dFz), std::abs(a.dFy_dFz - b.dFy_dFz)});
            const MfSlipDerivatives da = mf_slip_derivatives(t, sx, sy, Fz, mirrored);
            const MfSlipDerivatives db = mf_slip_derivatives(c, sx, sy, Fz, mirrored);
            for (double d : {da.Fx_sx - db.Fx_sx, da.Fx_sy - db.Fx_sy, da.Fy_sx - db.Fy_sx,
                             da.Fy_sy - db.Fy_sy})
              worst_slip = std::max(worst_slip, std::abs(d) / (Fz * 30.0));  // Kx ~ 20-30 Fz
          }
  }
  // Measured: 2.4e-15 of the load (forces), 5.8e-13 (load derivatives, dimensionless),
  // 3.1e-13 of 30 Fz (slip derivatives).
  EXPECT_LT(worst_force, 1e-14);
  EXPECT_LT(worst_load, 3e-12);
  EXPECT_LT(worst_slip, 3e-12);
}

// The lean load stage (the forces of a file whose lateral force depends on the load only
// through Dy, Ky and SVy, and whose Fx is proportional to it: the shipped file) is the
// general one's function: the same values and load derivatives to within rounding.
TEST(MagicFormulaShapeTables, TheLeanLoadStageIsTheGeneralOne) {
  MagicFormulaCoeffs signs = commonroad_ones(true);  // shifts and sign-dependent curvatures
  signs.PHY1 = 0.0026747;
  signs.PVY1 = 0.037318;
  signs.PEY3 = 0.2;
  signs.PEX4 = 0.3;
  signs.LMUY = 0.95;
  signs.LKY = 1.1;
  const MagicFormulaCoeffs shipped = *load_tyre_file("builtin:pac2002_commonroad.tir");
  double worst = 0.0;
  for (const MagicFormulaCoeffs& c :
       {tabulated(shipped), tabulated(signs), tabulated(commonroad_ones(false))})
    for (bool mirrored : {false, true})
      for (double sx : {-0.5, -0.03, 0.0, 0.04, 0.6})
        for (double sy : {-0.4, -0.02, 0.0, 0.01, 0.3}) {
          const MfSlip lean = mf_slip(c, sx, sy, mirrored);
          ASSERT_TRUE(lean.lean);
          MfSlip general = lean;
          general.lean = false;
          for (double Fz : {-5.0, 0.0, 200.0, 3000.0, 4850.0, 8000.0}) {
            const TyreForce a = mf_at_load(c, lean, Fz), b = mf_at_load(c, general, Fz);
            const double scale = std::max(Fz, 1.0);
            worst = std::max({worst, std::abs(a.Fx - b.Fx) / scale, std::abs(a.Fy - b.Fy) / scale,
                              std::abs(a.dFx_dFz - b.dFx_dFz), std::abs(a.dFy_dFz - b.dFy_dFz)});
          }
        }
  EXPECT_LT(worst, 1e-14);  // measured: 2.3e-16
  EXPECT_FALSE(mf_slip(tabulated(everything()), 0.1, 0.1, false).lean);
  EXPECT_FALSE(mf_slip(tabulated(fixed_curvatures()), 0.1, 0.1, false).lean);
  EXPECT_FALSE(mf_slip(shipped, 0.1, 0.1, false).lean);  // without tables: the formula's pass
}

// The plan a set's tables carry (which terms the set has, worked out once): written out
// here for the shipped file and with each coefficient the plan reads changed, and the
// forces with the tables those of the formula for each. The four factors the blow-out
// and the road ramp do not enter it (the burst tyre's ramped copies share the nominal
// set's tables and plan). A set handed tables without a plan (an MfShapes made by hand)
// works its plan out at each call.
TEST(MagicFormulaShapeTables, TheTablesCarryTheFormulasPlan) {
  const MagicFormulaCoeffs shipped = *load_tyre_file("builtin:pac2002_commonroad.tir");
  constexpr MfPlan all{.formed = true,
                       .any_vyk = true,
                       .gxa_fixed = true,
                       .fx_linear = true,
                       .gyk_fixed = true,
                       .lean_load = true};
  EXPECT_EQ(mf_detail::plan_of(shipped), all);
  EXPECT_EQ(mf_shapes_for(shipped)->plan, all);
  EXPECT_NE(MfPlan{}, all);  // a default plan is not formed
  const auto without = [&](auto... off) {
    MfPlan p = all;
    ((p.*off = false), ...);
    return p;
  };
  using P = MfPlan;
  const MfPlan no_fx = without(&P::fx_linear, &P::lean_load),
               no_gxa = without(&P::gxa_fixed, &P::fx_linear, &P::lean_load),
               no_gyk = without(&P::gyk_fixed, &P::lean_load), no_lean = without(&P::lean_load),
               no_vyk = without(&P::any_vyk);
  struct Change {
    double MagicFormulaCoeffs::*field;
    double value;
    MfPlan expected;
  };
  using C = MagicFormulaCoeffs;
  const Change changes[] = {
      {&C::PDX2, -0.1, no_fx},   {&C::PEX2, 0.2, no_fx},    {&C::PEX3, 0.1, no_fx},
      {&C::PKX2, 0.3, no_fx},    {&C::PKX3, -0.2, no_fx},   {&C::PHX2, 1e-3, no_fx},
      {&C::PVX2, 1e-3, no_fx},   {&C::REX2, 0.1, no_gxa},   {&C::REY2, 0.1, no_gyk},
      {&C::RHY2, 1e-3, no_gyk},  {&C::PDY2, -0.1, no_lean}, {&C::PEY2, 0.2, no_lean},
      {&C::PHY2, 1e-3, no_lean}, {&C::PVY2, 1e-3, no_lean}, {&C::RVY2, 0.01, no_lean},
      {&C::RVY5, 0.0, no_vyk},   {&C::RVY6, 0.0, no_vyk},   {&C::LVYKA, 0.0, no_vyk},
      {&C::RVY1, 0.0, no_vyk}};  // with RVY2 = 0: no SVyk (below: RVY2 != 0)
  std::vector<MagicFormulaCoeffs> sets;
  for (const Change& ch : changes) {
    MagicFormulaCoeffs c = shipped;
    c.*ch.field = ch.value;
    EXPECT_EQ(mf_detail::plan_of(c), ch.expected) << "change " << (&ch - changes);
    sets.push_back(c);
  }
  MagicFormulaCoeffs rvy2_only = shipped;
  rvy2_only.RVY1 = 0.0;
  rvy2_only.RVY2 = 0.01;
  EXPECT_EQ(mf_detail::plan_of(rvy2_only), no_lean);  // SVyk from RVY2 dfz: a load term
  sets.push_back(rvy2_only);
  // Against a plan that simplifies nothing (every term in the general load stage, every
  // shape from the formula): a plan that drops a term the set has shows here.
  MfShapes general;
  general.plan = {.formed = true, .any_vyk = true};
  for (const MagicFormulaCoeffs& c : sets) {
    const MagicFormulaCoeffs t = tabulated(c);
    MagicFormulaCoeffs g = c;
    g.shapes = &general;
    for (double sx : {-0.3, 0.02, 0.2})
      for (double sy : {-0.1, 0.05})
        for (double Fz : {2000.0, 6000.0}) {
          const TyreForce a = mf_force(t, sx, sy, Fz), b = mf_force(g, sx, sy, Fz);
          EXPECT_NEAR(a.Fx, b.Fx, 1e-12 * Fz) << (&c - sets.data()) << " " << sx << " " << sy;
          EXPECT_NEAR(a.Fy, b.Fy, 1e-12 * Fz) << (&c - sets.data()) << " " << sx << " " << sy;
          EXPECT_NEAR(a.dFy_dFz, b.dFy_dFz, 1e-11) << (&c - sets.data());
        }
  }
  for (double f : {0.0, 0.3, 1.7}) {
    MagicFormulaCoeffs c = shipped;
    c.LKX = c.LKY = c.LMUX = c.LMUY = f;
    EXPECT_EQ(mf_detail::plan_of(c), all) << f;
  }
  // Tables made by hand, without a plan: the set's own plan (SVyk kept), no table used.
  const MfShapes by_hand;
  MagicFormulaCoeffs c = shipped;
  c.shapes = &by_hand;
  for (double sx : {-0.3, 0.02, 0.2}) {
    const TyreForce a = mf_force(c, sx, 0.05, 4000.0), b = mf_force(shipped, sx, 0.05, 4000.0);
    EXPECT_NEAR(a.Fx, b.Fx, 1e-12 * 4000.0) << sx;
    EXPECT_NEAR(a.Fy, b.Fy, 1e-12 * 4000.0) << sx;
  }
}

// Beyond a table (|x| >= 255), at infinities and NaN, each shape is the formula's to the
// bit (the fallbacks of sine_shape, weight_shape, atan_of and the SVyk shape).
TEST(MagicFormulaShapeTables, BeyondTheTableTheFormulaAnswers) {
  const MagicFormulaCoeffs c = tabulated(commonroad_ones(true));
  const MfShapes& sh = *c.shapes;
  const double inf = std::numeric_limits<double>::infinity();
  const auto same = [](double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; };
  for (double x : {255.0, 300.0, -1e4, 1e300, inf, -inf}) {  // the formula's NaN at inf too
    const double C = 1.6411, E = 0.46403;
    EXPECT_TRUE(same(mf_detail::sine_shape<double>(sh.fx[0], C, x, E),
                     std::sin(C * std::atan(x - E * (x - std::atan(x))))))
        << x;
    EXPECT_TRUE(same(mf_detail::weight_shape<double>(sh.gxa, c.RCX1, x, c.REX1),
                     mf_detail::weight_shape_formula<double>(c.RCX1, x, c.REX1)))
        << x;
    EXPECT_EQ(mf_detail::atan_of(sh.atan, x), std::atan(x)) << x;
  }
  EXPECT_TRUE(std::isnan(mf_detail::atan_of(sh.atan, std::nan(""))));
  EXPECT_TRUE(std::isnan(mf_detail::sine_shape<double>(sh.fx[0], 1.6, std::nan(""), 0.4)));
  // SVyk's shape sin(RVY5 atan(RVY6 kappa)) far out: finite (kappa = -50: RVY6 kappa = 535).
  const MfSlip far = mf_slip(c, 50.0, 0.1, false),
               formula = mf_slip(commonroad_ones(true), 50.0, 0.1, false);
  EXPECT_EQ(far.sin_rvy56, formula.sin_rvy56);
  EXPECT_TRUE(std::isfinite(mf_slip(c, -inf, 0.1, false).sin_rvy56));
}

// E's clamp at 1 (PEX1 = 1.5, PEY1 = 1.2): the tables are made for the clamped E, as the
// formula uses it.
TEST(MagicFormulaShapeTables, TheCurvatureClampIsTheFormulas) {
  MagicFormulaCoeffs c = commonroad_ones(true);
  c.PEX1 = 1.5;
  c.PEY1 = 1.2;
  const MagicFormulaCoeffs t = tabulated(c);
  ASSERT_NE(t.shapes->fx[0], nullptr);
  ASSERT_NE(t.shapes->fy[0], nullptr);
  EXPECT_EQ(t.shapes->fx[0]->E, 1.0);
  EXPECT_EQ(t.shapes->fy[0]->E, 1.0);
  for (double sx : {-0.5, -0.05, 0.1, 0.8})
    for (double sy : {-0.3, 0.02, 0.4}) {
      const TyreForce a = mf_force(t, sx, sy, 4000.0), b = mf_force(c, sx, sy, 4000.0);
      EXPECT_NEAR(a.Fx, b.Fx, 1e-14 * 4000.0);
      EXPECT_NEAR(a.Fy, b.Fy, 1e-14 * 4000.0);
    }
}

// The cache: threads asking at once for a new shape get one table; past its capacity
// (256 tables), tables are still made (for their set only) and right.
TEST(MagicFormulaShapeTables, TheCacheUnderThreadsAndPastItsCapacity) {
  MagicFormulaCoeffs c = commonroad_ones(true);
  c.PCX1 = 1.23456;  // a shape no other test asks for
  std::vector<std::shared_ptr<const MfShapes>> got(4);
  {
    std::vector<std::thread> threads;
    for (int i = 0; i < 4; ++i) threads.emplace_back([&, i] { got[i] = mf_shapes_for(c); });
    for (std::thread& th : threads) th.join();
  }
  for (const auto& g : got) {
    ASSERT_NE(g->fx[0], nullptr);
    EXPECT_EQ(g->fx[0], got[0]->fx[0]);
  }
  for (int i = 0; i < 300; ++i) {  // 300 new shapes: past the cache's 256
    c.PCX1 = 1.3 + 1e-3 * i;
    const MagicFormulaCoeffs t = tabulated(c);
    ASSERT_NE(t.shapes->fx[0], nullptr) << i;
    if (i % 50 == 0 || i == 299) {
      EXPECT_NEAR(mf_force(t, -0.07, 0.0, 4000.0).Fx, mf_force(c, -0.07, 0.0, 4000.0).Fx,
                  1e-14 * 4000.0);
    }
  }
}
