// Arc tangent, sine and cosine for the legs' hot paths: polynomial, inlined, within ~1 ulp
// of the C library's functions (tests/cpp/test_fastmath.cpp measures it), and the same on
// every machine (plain double arithmetic, no table, no dispatch on the processor).
//
// Why: a step of the walking millipede takes ~25 arc tangents (the angles of the planted
// legs) and ~12 sines and cosines (sliding feet); libm's cost ~145 and ~260 instructions
// each, these ~40: ~9% of the step (docs/benchmarks.md).
// Coefficients: scripts/fastmath_coefficients.py (near-minimax fits, errors below 1e-19).
#pragma once

#include <algorithm>
#include <cmath>

namespace millipede::fastmath {

namespace detail {

// atan(t) = t + t^3 A(t^2) on |t| <= tan(pi/8), highest power first
constexpr double kAtan[] = {0.016285756855221028, -0.034570561981427744, 0.04551593220626549, -0.05230454270650244,
                            0.05878928997834775,  -0.06666424885738255,  0.07692296375032143, -0.09090908753500877,
                            0.11111111105155447,  -0.14285714285659828,  0.19999999999999804, -0.3333333333333333};
// sin(x) = x + x^3 S(x^2), cos(x) = 1 - x^2/2 + x^4 C(x^2) on |x| <= pi/4
constexpr double kSin[] = {-7.586697117706918e-13, 1.6058531618986147e-10,  -2.5052106232447578e-08,
                           2.7557319219339167e-06, -0.00019841269841265065, 0.008333333333333331,
                           -0.16666666666666666};
constexpr double kCos[] = {4.7458719020432915e-14,  -1.1470460887609959e-11, 2.087675579108042e-09,
                           -2.7557319221402824e-07, 2.4801587301584645e-05,  -0.0013888888888888887,
                           0.041666666666666664};
// pi/2 in three parts (the first two with 33 significant bits: k times them is exact for
// |k| < 2^20), pi/4 and pi/2 in two
constexpr double kPio2[3] = {1.5707963267341256, 6.077100506303966e-11, 2.0222662487959506e-21};
constexpr double kPio4Hi = 0.7853981633974483, kPio4Lo = 3.061616997868383e-17;
constexpr double kPio2Hi = 1.5707963267948966, kPio2Lo = 6.123233995736766e-17;
constexpr double kPiHi = 3.141592653589793, kPiLo = 1.2246467991473532e-16;
constexpr double kTanPi8 = 0.41421356237309503;

template <int N>
inline double horner(const double (&c)[N], double u) {
  double p = c[0];
  for (int i = 1; i < N; ++i) p = p * u + c[i];
  return p;
}

// atan(t) for |t| <= tan(pi/8) (a little more is harmless)
inline double atan_core(double t) {
  const double u = t * t;
  return t + t * u * horner(kAtan, u);
}

// sin and cos of r, |r| <= ~pi/4
inline void sincos_core(double r, double& s, double& c) {
  const double u = r * r;
  s = r + r * u * horner(kSin, u);
  c = (1.0 - 0.5 * u) + u * u * horner(kCos, u);
}

}  // namespace detail

/// atan2(y, x) [rad] in [-pi, pi]; non-finite or huge (>= 1e300) arguments and (0, 0) go to
/// std::atan2.
inline double atan2(double y, double x) {
  using namespace detail;
  const double ax = std::abs(x), ay = std::abs(y);
  const double lo = std::min(ax, ay), hi = std::max(ax, ay);
  if (!(hi < 1e300) || hi == 0.0) return std::atan2(y, x);
  double a;  // the angle of (ax, ay), in [0, pi/2]
  if (lo > kTanPi8 * hi) {
    // within pi/8 of the diagonal: pi/4 + atan((ay - ax) / (ay + ax)), whose difference is
    // exact (Sterbenz) once within a factor 2
    a = kPio4Hi + (atan_core((ay - ax) / (ay + ax)) + kPio4Lo);
  } else {
    a = atan_core(lo / hi);
    if (ay > ax) a = kPio2Hi - (a - kPio2Lo);  // atan(1/t) = pi/2 - atan(t)
  }
  if (x < 0.0) a = kPiHi - (a - kPiLo);
  return std::signbit(y) ? -a : a;
}

/// sin(x) and cos(x); |x| above 1e5 or non-finite go to std::sin and std::cos.
inline void sincos(double x, double& s, double& c) {
  using namespace detail;
  if (!(std::abs(x) <= 1e5)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  if (std::abs(x) < 1e-9) {  // x^3 / 6 below half an ulp of x (and sin(-0) = -0)
    s = x;
    c = 1.0;
    return;
  }
  if (std::abs(x) <= kPio4Hi) {
    sincos_core(x, s, c);
    return;
  }
  const double k = std::nearbyint(x * (1.0 / kPio2Hi));
  const double r = ((x - k * kPio2[0]) - k * kPio2[1]) - k * kPio2[2];
  double sr, cr;
  sincos_core(r, sr, cr);
  switch (static_cast<long long>(k) & 3) {
    case 0:
      s = sr, c = cr;
      break;
    case 1:
      s = cr, c = -sr;
      break;
    case 2:
      s = -sr, c = -cr;
      break;
    default:
      s = -cr, c = sr;
      break;
  }
}

}  // namespace millipede::fastmath
