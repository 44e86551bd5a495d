// Vec3 in the first three lanes of a 4-double SIMD value (GCC/Clang vector extension) for the
// pair loop: one instruction per component-wise operation instead of three. Lane 3 is zero on
// load and never read back; every component sees the same IEEE operations in the same order
// as with Vec3 (dot sums x, y, then z), so results are bit-identical to Vec3 code.
#pragma once
#include "geometry/vec3.hpp"

namespace pellet {

struct V4 {
  typedef double Raw __attribute__((vector_size(32)));
  typedef long long Mask __attribute__((vector_size(32)));
  Raw v;
  V4() : v{0, 0, 0, 0} {}
  explicit V4(Raw r) : v(r) {}
  static V4 of(const Vec3& a) { return V4(Raw{a.x, a.y, a.z, 0.0}); }
  static V4 of(const float* a) { return V4(Raw{double(a[0]), double(a[1]), double(a[2]), 0.0}); }
  Vec3 vec3() const { return {v[0], v[1], v[2]}; }
  V4& operator+=(const V4& o) {
    v += o.v;
    return *this;
  }
  V4& operator-=(const V4& o) {
    v -= o.v;
    return *this;
  }
};

inline V4 operator+(const V4& a, const V4& b) { return V4(a.v + b.v); }
inline V4 operator-(const V4& a, const V4& b) { return V4(a.v - b.v); }
inline V4 operator-(const V4& a) { return V4(-a.v); }
inline V4 operator*(double s, const V4& a) { return V4(s * a.v); }
inline V4 operator*(const V4& a, double s) { return V4(s * a.v); }
inline double dot(const V4& a, const V4& b) {
  const V4::Raw m = a.v * b.v;
  return m[0] + m[1] + m[2];
}
inline double norm2(const V4& a) { return dot(a, a); }
inline V4 cross(const V4& a, const V4& b) {
#if defined(__clang__)  // the fuzz build (tests/fuzz)
  const V4::Raw a_yzx = __builtin_shufflevector(a.v, a.v, 1, 2, 0, 3),
                a_zxy = __builtin_shufflevector(a.v, a.v, 2, 0, 1, 3),
                b_yzx = __builtin_shufflevector(b.v, b.v, 1, 2, 0, 3),
                b_zxy = __builtin_shufflevector(b.v, b.v, 2, 0, 1, 3);
  return V4(a_yzx * b_zxy - a_zxy * b_yzx);
#else
  const V4::Mask yzx{1, 2, 0, 3}, zxy{2, 0, 1, 3};
  return V4(__builtin_shuffle(a.v, yzx) * __builtin_shuffle(b.v, zxy) -
            __builtin_shuffle(a.v, zxy) * __builtin_shuffle(b.v, yzx));
#endif
}

// c ? a : b, lane by lane through a bit mask: no branch, and the selected value bit for bit.
inline V4 select(bool c, const V4& a, const V4& b) {
  const long long all = -static_cast<long long>(c);
  const V4::Mask m{all, all, all, all};
  return V4(reinterpret_cast<V4::Raw>((reinterpret_cast<V4::Mask>(a.v) & m) |
                                      (reinterpret_cast<V4::Mask>(b.v) & ~m)));
}

}  // namespace pellet
