#pragma once
// Intrinsic Tait-Bryan Euler angles (degrees) in the six orders, as BVH uses them:
// order "ZXY" means R = Rz(z) * Rx(x) * Ry(y) acting on column vectors.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

namespace vtmotion {

enum class EulerOrder : unsigned char { XYZ, XZY, YXZ, YZX, ZXY, ZYX };

// Axis indices (0 = X, 1 = Y, 2 = Z) of the order, first applied leftmost.
std::array<int, 3> axes_of(EulerOrder order);
std::string_view to_string(EulerOrder order);
std::optional<EulerOrder> parse_euler_order(std::string_view text);  // "ZXY", case-insensitive
std::optional<EulerOrder> euler_order_from_axes(int a0, int a1, int a2);

template <typename T>
inline T deg_to_rad(T deg) { return deg * T(M_PI / 180.0); }
inline double rad_to_deg(double rad) { return rad * (180.0 / M_PI); }

// The signed coordinate axis (+-X, +-Y, +-Z) nearest a direction: the one of its largest component.
inline Eigen::Vector3d nearest_signed_axis(const Eigen::Vector3d& v) {
  Eigen::Index i;
  v.cwiseAbs().maxCoeff(&i);
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  a[i] = v[i] >= 0 ? 1 : -1;
  return a;
}

// Elementary rotation about axis (0, 1, 2) by angle in radians.
template <typename T>
Eigen::Matrix<T, 3, 3> axis_rotation(int axis, const T& angle_rad) {
  using std::cos;
  using std::sin;
  const T c = cos(angle_rad), s = sin(angle_rad);
  Eigen::Matrix<T, 3, 3> r = Eigen::Matrix<T, 3, 3>::Identity();
  const int p = (axis + 1) % 3, q = (axis + 2) % 3;
  r(p, p) = c;
  r(p, q) = -s;
  r(q, p) = s;
  r(q, q) = c;
  return r;
}

// In place: m = m * axis_rotation(axis, c, s). Touches only two columns.
template <typename T>
inline void right_multiply_axis(Eigen::Matrix<T, 3, 3>& m, int axis, const T& c, const T& s) {
  const int p = (axis + 1) % 3, q = (axis + 2) % 3;
  for (int r = 0; r < 3; ++r) {
    const T mp = m(r, p), mq = m(r, q);
    m(r, p) = mp * c + mq * s;
    m(r, q) = mq * c - mp * s;
  }
}

// angles_deg[k] is the angle about axes_of(order)[k].
template <typename T>
Eigen::Matrix<T, 3, 3> euler_to_matrix(EulerOrder order, const Eigen::Matrix<T, 3, 1>& angles_deg) {
  using std::cos;
  using std::sin;
  const auto ax = axes_of(order);
  Eigen::Matrix<T, 3, 3> m = Eigen::Matrix<T, 3, 3>::Identity();
  for (int k = 0; k < 3; ++k) {
    const T a = deg_to_rad(angles_deg[k]);
    right_multiply_axis(m, ax[k], T(cos(a)), T(sin(a)));
  }
  return m;
}

Eigen::Quaterniond euler_to_quaternion(EulerOrder order, const Eigen::Vector3d& angles_deg);

// Matrix (orthonormal) to the Euler triple of `order`, in degrees. Of the equivalent triples
// (the twin (a+180, 180-b, c+180) and every 360 shift) returns the one nearest `previous_deg`
// when given; at gimbal lock keeps the first angle at the previous one's value.
Eigen::Vector3d matrix_to_euler(EulerOrder order, const Eigen::Matrix3d& m,
                                const std::optional<Eigen::Vector3d>& previous_deg = std::nullopt);
Eigen::Vector3d quaternion_to_euler(EulerOrder order, const Eigen::Quaterniond& q,
                                    const std::optional<Eigen::Vector3d>& previous_deg = std::nullopt);

// Of the triples equivalent to `angles_deg` in `order`, the one nearest `previous_deg`.
Eigen::Vector3d nearest_equivalent_euler(const Eigen::Vector3d& angles_deg, const Eigen::Vector3d& previous_deg);

}  // namespace vtmotion
