// The legs' arc tangent, sine and cosine (cpp/src/util/fastmath.hpp) against the C library's.
#include <cmath>
#include <limits>
#include <random>

#include <catch2/catch.hpp>

#include "util/fastmath.hpp"

namespace {

// |a - b| in units of the spacing of doubles at b (at least the smallest normal's)
double ulps(double a, double b) {
  const double m = std::max(std::abs(b), std::numeric_limits<double>::min());
  return std::abs(a - b) / (std::nextafter(m, HUGE_VAL) - m);
}

}  // namespace

TEST_CASE("fastmath::atan2 is within 2 ulp of std::atan2 in every quadrant", "[fastmath]") {
  std::mt19937_64 rng(7);
  double worst = 0.0;
  for (double scale : {1e-300, 1e-8, 1.0, 1e8, 1e300}) {
    std::uniform_real_distribution<double> u(-scale, scale);
    for (int i = 0; i < 200000; ++i) {
      const double y = u(rng), x = u(rng);
      worst = std::max(worst, ulps(millipede::fastmath::atan2(y, x), std::atan2(y, x)));
    }
  }
  // the angles of legs: small y over positive x
  std::uniform_real_distribution<double> ahead(-0.02, 0.02), out(0.02, 0.03);
  for (int i = 0; i < 200000; ++i) {
    const double y = ahead(rng), x = out(rng);
    worst = std::max(worst, ulps(millipede::fastmath::atan2(y, x), std::atan2(y, x)));
  }
  INFO("largest error " << worst << " ulp");
  CHECK(worst <= 2.0);
}

TEST_CASE("fastmath::atan2 gives std::atan2's special values", "[fastmath]") {
  const double inf = HUGE_VAL, nan = std::nan("");
  for (double y : {0.0, -0.0, 1.0, -1.0, inf, -inf}) {
    for (double x : {0.0, -0.0, 1.0, -1.0, inf, -inf}) {
      const double a = millipede::fastmath::atan2(y, x), b = std::atan2(y, x);
      INFO("atan2(" << y << ", " << x << ")");
      CHECK(a == b);
      CHECK(std::signbit(a) == std::signbit(b));
    }
  }
  CHECK(std::isnan(millipede::fastmath::atan2(nan, 1.0)));
  CHECK(std::isnan(millipede::fastmath::atan2(1.0, nan)));
}

TEST_CASE("fastmath::sincos is within 2 ulp of std::sin and std::cos", "[fastmath]") {
  std::mt19937_64 rng(11);
  double worst_s = 0.0, worst_c = 0.0;
  for (double range : {0.4, 1.6, 3.2, 7.0, 100.0, 1e5}) {
    std::uniform_real_distribution<double> u(-range, range);
    for (int i = 0; i < 200000; ++i) {
      const double x = u(rng);
      double s, c;
      millipede::fastmath::sincos(x, s, c);
      // an absolute floor near the zeros, where the reduced argument's last bit shows
      worst_s = std::max(worst_s, std::min(ulps(s, std::sin(x)), std::abs(s - std::sin(x)) / 1.2e-16));
      worst_c = std::max(worst_c, std::min(ulps(c, std::cos(x)), std::abs(c - std::cos(x)) / 1.2e-16));
    }
  }
  INFO("largest error: sin " << worst_s << ", cos " << worst_c << " ulp");
  CHECK(worst_s <= 2.0);
  CHECK(worst_c <= 2.0);
  double s, c;
  millipede::fastmath::sincos(0.0, s, c);
  CHECK(s == 0.0);
  CHECK(c == 1.0);
  millipede::fastmath::sincos(-0.0, s, c);
  CHECK(std::signbit(s));
  millipede::fastmath::sincos(std::nan(""), s, c);
  CHECK((std::isnan(s) && std::isnan(c)));
  millipede::fastmath::sincos(HUGE_VAL, s, c);
  CHECK((std::isnan(s) && std::isnan(c)));
}
