#include "vtmotion/rotation.hpp"

#include <cctype>

namespace vtmotion {

namespace {
constexpr std::array<std::array<int, 3>, 6> kAxes = {{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
constexpr std::array<std::string_view, 6> kNames = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};

double wrap_near(double angle, double reference) {
  return angle - 360.0 * std::round((angle - reference) / 360.0);
}
}  // namespace

std::array<int, 3> axes_of(EulerOrder order) { return kAxes[static_cast<int>(order)]; }
std::string_view to_string(EulerOrder order) { return kNames[static_cast<int>(order)]; }

std::optional<EulerOrder> parse_euler_order(std::string_view text) {
  if (text.size() != 3) return std::nullopt;
  int a[3];
  for (int k = 0; k < 3; ++k) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(text[k])));
    if (c < 'X' || c > 'Z') return std::nullopt;
    a[k] = c - 'X';
  }
  return euler_order_from_axes(a[0], a[1], a[2]);
}

std::optional<EulerOrder> euler_order_from_axes(int a0, int a1, int a2) {
  for (int i = 0; i < 6; ++i)
    if (kAxes[i][0] == a0 && kAxes[i][1] == a1 && kAxes[i][2] == a2) return static_cast<EulerOrder>(i);
  return std::nullopt;
}

Eigen::Quaterniond euler_to_quaternion(EulerOrder order, const Eigen::Vector3d& angles_deg) {
  const auto ax = axes_of(order);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int k = 0; k < 3; ++k)
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(deg_to_rad(angles_deg[k]), Eigen::Vector3d::Unit(ax[k])));
  return q.normalized();
}

Eigen::Vector3d nearest_equivalent_euler(const Eigen::Vector3d& a, const Eigen::Vector3d& prev) {
  Eigen::Vector3d best;
  double best_d = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d twins[2] = {a, Eigen::Vector3d(a[0] + 180.0, 180.0 - a[1], a[2] + 180.0)};
  for (const auto& t : twins) {
    Eigen::Vector3d c(wrap_near(t[0], prev[0]), wrap_near(t[1], prev[1]), wrap_near(t[2], prev[2]));
    const double d = (c - prev).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

Eigen::Vector3d matrix_to_euler(EulerOrder order, const Eigen::Matrix3d& m, const std::optional<Eigen::Vector3d>& previous) {
  // R = R_i(a) R_j(b) R_k(c); s = +1 for an even permutation (i, j, k), -1 for odd.
  const auto ax = axes_of(order);
  const int i = ax[0], j = ax[1], k = ax[2];
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double cb = std::hypot(m(i, i), m(i, j));
  // Below this cos(b) the first angle is numerically undefined (gimbal lock). The matrix is still
  // reproduced to about kLock whatever first angle is kept, because b and c are solved below from
  // what the first angle leaves.
  constexpr double kLock = 1e-12;
  double a;
  if (cb > kLock) {
    a = std::atan2(-s * m(j, k), m(k, k));
  } else {
    // Gimbal lock: only a +/- c is defined. Keep a at the previous value (or 0).
    a = previous ? deg_to_rad((*previous)[0]) : 0.0;
  }
  // K = R_i(a)^T R = R_j(b) R_k(c): b from K's column k (R_k leaves axis k alone), c from K's row j
  // (R_j leaves axis j alone). Solving b and c from K rather than from R's entries keeps the triple
  // exact near the lock, where a from atan2 of two tiny entries is only approximate.
  const Eigen::Matrix3d kmat = axis_rotation(i, a).transpose() * m;
  const double b = std::atan2(s * kmat(i, k), kmat(k, k));
  const double c = std::atan2(s * kmat(j, i), kmat(j, j));
  Eigen::Vector3d out(rad_to_deg(a), rad_to_deg(b), rad_to_deg(c));
  if (previous) {
    if (cb > kLock) {
      out = nearest_equivalent_euler(out, *previous);
    } else {
      out[0] = (*previous)[0];
      out[1] = wrap_near(out[1], (*previous)[1]);
      out[2] = wrap_near(out[2], (*previous)[2]);
    }
  }
  return out;
}

Eigen::Vector3d quaternion_to_euler(EulerOrder order, const Eigen::Quaterniond& q, const std::optional<Eigen::Vector3d>& previous) {
  return matrix_to_euler(order, q.normalized().toRotationMatrix(), previous);
}

}  // namespace vtmotion
