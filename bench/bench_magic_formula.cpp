// Benchmarks of the Magic Formula tyre: one evaluation with its load derivatives, the two
// stages apart, and the slip derivatives, with the project's dual numbers and (when Eigen
// is installed) with Eigen's AutoDiffScalar for comparison. Numbers: docs/performance.md.
#include <benchmark/benchmark.h>

#include <string>

#include "blowout/magic_formula.hpp"
#include "blowout/tir.hpp"

#ifdef BLOWOUT_HAVE_EIGEN
#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

// Eigen 3.4's AutoDiffScalar has atan2 but no atan: the same rule as its other functions.
namespace Eigen {
template <class D>
AutoDiffScalar<typename internal::remove_all<D>::type::PlainObject> atan(
    const AutoDiffScalar<D>& x) {
  using Plain = typename internal::remove_all<D>::type::PlainObject;
  const double v = x.value();
  return AutoDiffScalar<Plain>(std::atan(v), x.derivatives() * (1.0 / (1.0 + v * v)));
}
}  // namespace Eigen

namespace blowout::mf_detail {
template <int N>
struct AdTraits<Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>> {
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;
  static AD variable(double v, int i) { return AD(v, N, i); }
  static double derivative(const AD& x, int i) { return x.derivatives()[i]; }
  static AD chain(const AD& x, double f, double df) { return AD(f, x.derivatives() * df); }
};
}  // namespace blowout::mf_detail
#endif

using namespace blowout;

namespace {

const MagicFormulaCoeffs& shipped() {
  static const MagicFormulaCoeffs c =
      read_tir_file(std::string(BLOWOUT_SOURCE_DIR) + "/data/tyres/pac2002_commonroad.tir");
  return c;
}

// The shipped tyre with load-dependent combined-slip weights (REX2, REY2, RHY2 != 0):
// the load stage then evaluates the weights too.
const MagicFormulaCoeffs& load_dependent() {
  static const MagicFormulaCoeffs c = [] {
    MagicFormulaCoeffs k = shipped();
    k.PDX2 = -0.16395;
    k.PKX2 = 0.48896;
    k.PKX3 = 0.21253;
    k.PDY2 = -0.18033;
    k.REX2 = 0.1;
    k.REY2 = 0.05;
    k.RHY2 = 0.002;
    return k;
  }();
  return c;
}

// The shipped tyre with its shape tables, as the simulation evaluates it.
const MagicFormulaCoeffs& tabulated() {
  static const std::shared_ptr<const MfShapes> tables = mf_shapes_for(shipped());
  static const MagicFormulaCoeffs c = [] {
    MagicFormulaCoeffs k = shipped();
    k.shapes = tables.get();
    return k;
  }();
  return c;
}

const MagicFormulaCoeffs& coeffs(const benchmark::State& state) {
  return state.range(0) == 0 ? shipped() : state.range(0) == 1 ? load_dependent() : tabulated();
}

template <class AD1>
void BM_MfForce(benchmark::State& state) {
  const MagicFormulaCoeffs& c = coeffs(state);
  double sx = 0.05, sy = 0.03, fz = 4000.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sx);
    benchmark::DoNotOptimize(sy);
    benchmark::DoNotOptimize(fz);
    const MfSlip s = mf_slip(c, sx, sy, false);
    const TyreForce f = mf_detail::at_load<AD1>(c, s, fz);
    benchmark::DoNotOptimize(f);
  }
}

void BM_MfSlip(benchmark::State& state) {
  const MagicFormulaCoeffs& c = coeffs(state);
  double sx = 0.05, sy = 0.03;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sx);
    benchmark::DoNotOptimize(sy);
    const MfSlip s = mf_slip(c, sx, sy, false);
    benchmark::DoNotOptimize(s);
  }
}

template <class AD1>
void BM_MfAtLoad(benchmark::State& state) {
  const MagicFormulaCoeffs& c = coeffs(state);
  const MfSlip s = mf_slip(c, 0.05, 0.03, false);
  double fz = 4000.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fz);
    const TyreForce f = mf_detail::at_load<AD1>(c, s, fz);
    benchmark::DoNotOptimize(f);
  }
}

template <class AD2>
void BM_MfSlipDerivatives(benchmark::State& state) {
  const MagicFormulaCoeffs& c = coeffs(state);
  double sx = 0.05, sy = 0.03, fz = 4000.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sx);
    benchmark::DoNotOptimize(fz);
    double d[4];
    mf_detail::slip_derivatives<AD2>(c, sx, sy, fz, false, d[0], d[1], d[2], d[3]);
    benchmark::DoNotOptimize(d);
  }
}

// The public functions (they use the dual numbers).
void BM_MfForcePublic(benchmark::State& state) {
  const MagicFormulaCoeffs& c = coeffs(state);
  double sx = 0.05, sy = 0.03, fz = 4000.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sx);
    benchmark::DoNotOptimize(fz);
    const TyreForce f = mf_force(c, sx, sy, fz);
    benchmark::DoNotOptimize(f);
  }
}

}  // namespace

// Argument: 0 the shipped tyre, 1 with load-dependent combined-slip weights, 2 the
// shipped tyre with its shape tables (the simulation's evaluation).
BENCHMARK(BM_MfForcePublic)->Arg(0)->Arg(1)->Arg(2);
BENCHMARK(BM_MfSlip)->Arg(0)->Arg(1)->Arg(2);
BENCHMARK_TEMPLATE(BM_MfForce, Dual<1>)->Arg(0)->Arg(1)->Arg(2);
BENCHMARK_TEMPLATE(BM_MfAtLoad, Dual<1>)->Arg(0)->Arg(1)->Arg(2);
BENCHMARK_TEMPLATE(BM_MfSlipDerivatives, Dual<2>)->Arg(0)->Arg(1)->Arg(2);
#ifdef BLOWOUT_HAVE_EIGEN
using Ad1 = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;
using Ad2 = Eigen::AutoDiffScalar<Eigen::Matrix<double, 2, 1>>;
BENCHMARK_TEMPLATE(BM_MfForce, Ad1)->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_MfAtLoad, Ad1)->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_MfSlipDerivatives, Ad2)->Arg(0)->Arg(1);
#endif
