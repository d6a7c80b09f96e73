// Vector and torsion angles (DOMAIN.md section 3): the checked forward map, its exact inverse and
// per-frame / per-motion evaluation.
//
// Frame attached to the references (the inverse uses it, the forward map is the same geometry):
//   e_axis = (x(r1) - x(r2)) / |.|      polar axis (= -a / |a|)
//   e0     = part of x(r3) - x(r2) orthogonal to e_axis, normalised   (omega = 0: bone in the plane
//            (r3, r2, r1), on r3's side: the IUPAC "cis" position)
//   e90    = e_axis x e0                (omega = 90: a right-handed quarter turn about e_axis)
//   b / |b| = -cos(zeta) e_axis + sin(zeta) (cos(omega) e0 + sin(omega) e90)
// zeta = 180 is the straight chain (the bone continues along e_axis).
#include <cmath>
#include <limits>

#include "vtmotion/kinematics.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 180.0 / M_PI;
}  // namespace

void vector_torsion_checked(const Eigen::Vector3d& x_r3, const Eigen::Vector3d& x_r2, const Eigen::Vector3d& x_r1,
                            const Eigen::Vector3d& x_v, double& zeta_deg, double& omega_deg) {
  const Eigen::Vector3d a = x_r2 - x_r1;
  const Eigen::Vector3d b = x_v - x_r1;
  const double na = a.norm(), nb = b.norm();
  if (!(na > 0.0) || !(nb > 0.0) || !std::isfinite(na) || !std::isfinite(nb)) {
    zeta_deg = kNaN;
    omega_deg = kNaN;
    return;
  }
  const Eigen::Vector3d axb = a.cross(b);
  const double s_axb = axb.norm();
  zeta_deg = std::atan2(s_axb, a.dot(b)) * kDeg;
  const Eigen::Vector3d b1 = x_r2 - x_r3;
  const Eigen::Vector3d b2 = -a;
  const Eigen::Vector3d n1 = b1.cross(b2);
  const Eigen::Vector3d n2 = b2.cross(b);
  const double nb1 = b1.norm();
  if (!(n1.norm() > kDegenerateSine * nb1 * na) || !(s_axb > kDegenerateSine * na * nb)) {
    omega_deg = kNaN;
    return;
  }
  double w = std::atan2(na * b1.dot(n2), n1.dot(n2)) * kDeg;
  if (w < 0.0) w += 360.0;
  if (w >= 360.0) w -= 360.0;  // -tiny + 360 rounds to 360
  omega_deg = w;
}

Eigen::Vector3d place_from_vector_torsion(const Eigen::Vector3d& x_r3, const Eigen::Vector3d& x_r2,
                                          const Eigen::Vector3d& x_r1, double zeta_deg, double omega_deg,
                                          double length) {
  const Eigen::Vector3d axis = x_r1 - x_r2;
  const double na = axis.norm();
  const Eigen::Vector3d nan3 = Eigen::Vector3d::Constant(kNaN);
  if (!(na > 0.0) || !std::isfinite(na) || !std::isfinite(zeta_deg) || !std::isfinite(length)) return nan3;
  const Eigen::Vector3d e_axis = axis / na;
  const double st = std::sin(zeta_deg / kDeg), ct = std::cos(zeta_deg / kDeg);
  const Eigen::Vector3d u = x_r3 - x_r2;
  const Eigen::Vector3d perp = u - u.dot(e_axis) * e_axis;
  const double np = perp.norm();
  // Collinear references (the azimuth has no origin) or an undefined omega (the bone on the axis):
  // only the poles are still defined; within kDegenerateSine of one, the pole is the answer.
  const bool on_pole = std::abs(st) <= kDegenerateSine;
  if (!(np > kDegenerateSine * u.norm()) || !std::isfinite(omega_deg))
    return on_pole ? Eigen::Vector3d(x_r1 - length * ct * e_axis) : nan3;
  const Eigen::Vector3d e0 = perp / np;
  const Eigen::Vector3d e90 = e_axis.cross(e0);
  const double sw = std::sin(omega_deg / kDeg), cw = std::cos(omega_deg / kDeg);
  return x_r1 + length * (-ct * e_axis + st * (cw * e0 + sw * e90));
}

double frame_angle_deg(const Eigen::Vector3d& x_r3, const Eigen::Vector3d& x_r2, const Eigen::Vector3d& x_r1) {
  const Eigen::Vector3d b1 = x_r2 - x_r3, b2 = x_r1 - x_r2;
  if (!(b1.norm() > 0.0) || !(b2.norm() > 0.0)) return kNaN;
  return std::atan2(b1.cross(b2).norm(), std::abs(b1.dot(b2))) * kDeg;
}

bool frame_defined(const Eigen::Vector3d& x_r3, const Eigen::Vector3d& x_r2, const Eigen::Vector3d& x_r1) {
  return frame_angle_deg(x_r3, x_r2, x_r1) >= kUndefinedFrameDeg;  // false for NaN
}

void frame_angles(const std::vector<ReferenceJoints>& refs, const Eigen::Vector3d* x, double* zeta_deg,
                  double* omega_deg) {
  for (std::size_t k = 0; k < refs.size(); ++k) {
    const ReferenceJoints& r = refs[k];
    vector_torsion_checked(x[r.refs[2]], x[r.refs[1]], x[r.refs[0]], x[r.joint], zeta_deg[k], omega_deg[k]);
    if (!std::isnan(omega_deg[k]) && !frame_defined(x[r.refs[2]], x[r.refs[1]], x[r.refs[0]])) omega_deg[k] = kNaN;
  }
}

MotionAngles motion_angles(const Skeleton& skeleton, const Motion& motion, std::vector<ReferenceJoints> refs,
                           FrameRange range, int threads) {
  const FrameRange r = resolve(range, motion.frame_count);
  MotionAngles out;
  out.refs = std::move(refs);
  out.first_frame = r.begin;
  out.step = r.step;
  out.frames = (r.end - r.begin + r.step - 1) / r.step;
  const std::size_t m = out.refs.size();
  out.zeta_deg.assign(static_cast<std::size_t>(out.frames) * m, kNaN);
  out.omega_deg.assign(static_cast<std::size_t>(out.frames) * m, kNaN);
  if (m == 0) return out;
  const int n = skeleton.joint_count();
  // In blocks, so memory stays bounded for long motions.
  constexpr int kBlock = 4096;
  for (int f0 = 0; f0 < out.frames; f0 += kBlock) {
    const int count = std::min(kBlock, out.frames - f0);
    FrameRange block{r.begin + f0 * r.step, r.begin + (f0 + count - 1) * r.step + 1, r.step};
    const std::vector<Eigen::Vector3d> x = world_positions(skeleton, motion, block, threads);
    for (int k = 0; k < count; ++k)
      frame_angles(out.refs, x.data() + static_cast<std::size_t>(k) * n, out.zeta_deg.data() + (f0 + k) * m,
                   out.omega_deg.data() + (f0 + k) * m);
  }
  return out;
}

Eigen::Vector3d direction_from_vector_torsion(double zeta_deg, double omega_deg) {
  const double polar = (180.0 - zeta_deg) / kDeg;
  const double az = omega_deg / kDeg;
  return {std::sin(polar) * std::cos(az), std::sin(polar) * std::sin(az), std::cos(polar)};
}

void vector_torsion_from_direction(const Eigen::Vector3d& u, double& zeta_deg, double& omega_deg) {
  const double r_xy = std::hypot(u.x(), u.y());
  zeta_deg = std::atan2(r_xy, -u.z()) * kDeg;
  if (r_xy == 0.0) {
    omega_deg = 0.0;
    return;
  }
  double w = std::atan2(u.y(), u.x()) * kDeg;
  if (w < 0.0) w += 360.0;
  if (w >= 360.0) w -= 360.0;
  omega_deg = w;
}

}  // namespace vtmotion
