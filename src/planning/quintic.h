// Quintic Hermite curves in the plane: the polynomial r(u), u in [0, 1], that matches a given
// position, first and second derivative at both ends. Internal to the planning module.
#pragma once

#include <array>
#include <cmath>

namespace carbench::planning {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

class QuinticCurve {
 public:
  // The curve with r(0) = p0, r'(0) = d0, r''(0) = dd0, r(1) = p1, r'(1) = d1, r''(1) = dd1
  // (derivatives with respect to u).
  static QuinticCurve hermite(const Vec2& p0, const Vec2& d0, const Vec2& dd0, const Vec2& p1, const Vec2& d1,
                              const Vec2& dd1) {
    QuinticCurve c;
    c.x_ = coefficients(p0.x, d0.x, dd0.x, p1.x, d1.x, dd1.x);
    c.y_ = coefficients(p0.y, d0.y, dd0.y, p1.y, d1.y, dd1.y);
    return c;
  }

  Vec2 position(double u) const { return {eval(x_, u), eval(y_, u)}; }
  Vec2 firstDerivative(double u) const { return {eval1(x_, u), eval1(y_, u)}; }
  Vec2 secondDerivative(double u) const { return {eval2(x_, u), eval2(y_, u)}; }

  // |r'(u)|: arc length per unit of u.
  double speed(double u) const {
    const Vec2 d = firstDerivative(u);
    return std::hypot(d.x, d.y);
  }

  // Signed curvature (1/m, positive turns left) at u; infinite at a cusp (r' = 0).
  double curvature(double u) const {
    const Vec2 d = firstDerivative(u);
    const Vec2 dd = secondDerivative(u);
    const double n = std::hypot(d.x, d.y);
    return (d.x * dd.y - d.y * dd.x) / (n * n * n);
  }

 private:
  using Coefficients = std::array<double, 6>;  // c0 + c1 u + ... + c5 u^5

  static Coefficients coefficients(double p0, double d0, double dd0, double p1, double d1, double dd1) {
    const double dp = p1 - p0;
    return {p0,
            d0,
            0.5 * dd0,
            0.5 * (20.0 * dp - (8.0 * d1 + 12.0 * d0) - (3.0 * dd0 - dd1)),
            0.5 * (-30.0 * dp + (14.0 * d1 + 16.0 * d0) + (3.0 * dd0 - 2.0 * dd1)),
            0.5 * (12.0 * dp - 6.0 * (d1 + d0) - (dd0 - dd1))};
  }
  static double eval(const Coefficients& c, double u) {
    return c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
  }
  static double eval1(const Coefficients& c, double u) {
    return c[1] + u * (2.0 * c[2] + u * (3.0 * c[3] + u * (4.0 * c[4] + u * 5.0 * c[5])));
  }
  static double eval2(const Coefficients& c, double u) {
    return 2.0 * c[2] + u * (6.0 * c[3] + u * (12.0 * c[4] + u * 20.0 * c[5]));
  }

  Coefficients x_{};
  Coefficients y_{};
};

// The quintic smoothstep 10u^3 - 15u^4 + 6u^5 (0 at u <= 0, 1 at u >= 1; first and second
// derivatives vanish at both ends) and its derivative 30 u^2 (1 - u)^2 (integral 1 over [0, 1]).
inline double smoothstep5(double u) {
  if (u <= 0.0) return 0.0;
  if (u >= 1.0) return 1.0;
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}
inline double smoothstep5Derivative(double u) {
  if (u <= 0.0 || u >= 1.0) return 0.0;
  const double v = u * (1.0 - u);
  return 30.0 * v * v;
}

}  // namespace carbench::planning
