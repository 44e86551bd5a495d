// Bracketed scalar root finding (Brent 1973: inverse quadratic / secant steps safeguarded by
// bisection). Used by the liquid-bridge closures; header-only, no allocation.
#pragma once
#include <cmath>
#include <limits>
#include <utility>

namespace pellet::liquid {

struct RootResult {
  double x = 0;            // best root estimate
  double fx = 0;           // f(x)
  int iterations = 0;      // function evaluations after the two bracket ends
  bool bracketed = false;  // false: f(lo), f(hi) had the same sign, x is the end with smaller |f|
};

// Finds x in [lo, hi] with f(x) = 0, given f(lo) and f(hi) of opposite sign (or one zero).
// Stops when |f| <= ftol, or the bracket is narrower than xtol + 4 eps |x|, or after max_iter.
// Brent, "Algorithms for Minimization without Derivatives" (1973), ch. 4, algorithm zero.
template <class F>
RootResult brent(F&& f, double lo, double hi, double flo, double fhi, double ftol, double xtol,
                 int max_iter = 200) {
  RootResult r;
  double a = lo, b = hi, fa = flo, fb = fhi;
  if (fa == 0) return {a, fa, 0, true};
  if (fb == 0) return {b, fb, 0, true};
  if ((fa > 0) == (fb > 0)) {
    r.bracketed = false;
    r.x = std::fabs(fa) < std::fabs(fb) ? a : b;
    r.fx = std::fabs(fa) < std::fabs(fb) ? fa : fb;
    return r;
  }
  r.bracketed = true;
  double c = a, fc = fa, d = b - a, e = d;
  const double eps = std::numeric_limits<double>::epsilon();
  for (int it = 0; it < max_iter; ++it) {
    if ((fb > 0) == (fc > 0)) {  // keep the root between b and c
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::fabs(fc) < std::fabs(fb)) {  // b is the best estimate
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol = 2 * eps * std::fabs(b) + 0.5 * xtol;
    const double m = 0.5 * (c - b);
    if (std::fabs(m) <= tol || std::fabs(fb) <= ftol) {
      r.x = b;
      r.fx = fb;
      r.iterations = it;
      return r;
    }
    if (std::fabs(e) >= tol && std::fabs(fa) > std::fabs(fb)) {
      double p, q;
      const double s = fb / fa;
      if (a == c) {  // secant
        p = 2 * m * s;
        q = 1 - s;
      } else {  // inverse quadratic interpolation
        const double qq = fa / fc, rr = fb / fc;
        p = s * (2 * m * qq * (qq - rr) - (b - a) * (rr - 1));
        q = (qq - 1) * (rr - 1) * (s - 1);
      }
      if (p > 0)
        q = -q;
      else
        p = -p;
      if (2 * p < std::fmin(3 * m * q - std::fabs(tol * q), std::fabs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = m;
        e = m;
      }
    } else {
      d = m;
      e = m;
    }
    a = b;
    fa = fb;
    b += std::fabs(d) > tol ? d : (m > 0 ? tol : -tol);
    fb = f(b);
  }
  r.x = b;
  r.fx = fb;
  r.iterations = max_iter;
  return r;
}

template <class F>
RootResult brent(F&& f, double lo, double hi, double ftol, double xtol, int max_iter = 200) {
  return brent(f, lo, hi, f(lo), f(hi), ftol, xtol, max_iter);
}

}  // namespace pellet::liquid
