#pragma once
// The cost functors of the retargeting problem (DOMAIN.md section 4), one struct per term, in the style
// of Ceres' examples: a templated operator(), a static Create.
//
// Unknowns per frame: the target root translation t (3, file units) and, for every mapped joint m, a
// rotation increment delta_m (angle-axis, radians, 3) on the frame's initial world rotation:
//   world_from_joint(m) = R(delta_m) * initial_world_from_joint(m).
// Joints without a source keep their rest local rotation, so they turn with their nearest mapped
// ancestor (their "owner"). Any point's world position is then a sum over the owners along its path:
//   x = t + fixed + sum_k R(delta_k) * initial_world_from_joint(k) * a_k,
// a_k the rest offsets the owner k carries (PointModel). A bone's direction depends on one block only,
// and positions relative to a common ancestor do not depend on t or on the ancestors above it.
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Core>
#include <memory>
#include <type_traits>
#include <vector>

#include "vtmotion/region_penalty.hpp"

namespace vtmotion {

// A point of the target as a function of the unknowns (see above). Slots index the rotation blocks.
struct PointTerm {
  int slot = 0;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // rest offsets carried by the slot's joint, its local frame
};
struct PointModel {
  bool uses_root = false;                       // adds t
  Eigen::Vector3d fixed = Eigen::Vector3d::Zero();  // part carried by joints that never move (unmapped root)
  std::vector<PointTerm> terms;
};

// The frame's initial world rotations, per slot; the functors read them (and their goals) through
// pointers, so one problem is built once and re-solved frame after frame.
struct RetargetFrameRotations {
  std::vector<Eigen::Matrix3d> initial_world_from_joint;
};

// The blocks a point depends on: t first when used, then one block per distinct slot.
struct PointBlocks {
  int root_param = -1;
  std::vector<int> slots;          // parameter k (after t) is the block of slots[k]
  std::vector<int> param_of_slot;  // slot -> parameter index, -1 if unused (size = slot count)
};
PointBlocks point_blocks(const std::vector<const PointModel*>& points, int slot_count);

namespace retarget_detail {
// The parameters' values without derivatives (up to 16 blocks of 3), for cheap checks before a Jet
// evaluation: a term that is exactly 0 with a zero gradient at this point is returned as such.
struct ScalarParams {
  std::array<std::array<double, 3>, 16> values{};
  std::array<const double*, 16> pointers{};
  template <typename T>
  ScalarParams(T const* const* params, std::size_t count) {
    for (std::size_t b = 0; b < count && b < 16; ++b) {
      for (int i = 0; i < 3; ++i) values[b][i] = penalty_detail::scalar_part(params[b][i]);
      pointers[b] = values[b].data();
    }
  }
  const double* const* get() const { return pointers.data(); }
};
inline std::size_t block_count(const PointBlocks& b) { return b.slots.size() + (b.root_param >= 0 ? 1 : 0); }
// x = fixed (+ t) + sum_k R(delta_k) W0_k a_k; params[0] is t when uses_root, then the terms' blocks in
// order of `blocks` (slot -> parameter index).
template <typename T>
Eigen::Matrix<T, 3, 1> point(const PointModel& p, const RetargetFrameRotations& rot, T const* const* params,
                             const std::vector<int>& param_of_slot, int root_param) {
  Eigen::Matrix<T, 3, 1> x = p.fixed.cast<T>();
  if (p.uses_root) x += Eigen::Map<const Eigen::Matrix<T, 3, 1>>(params[root_param]);
  for (const PointTerm& term : p.terms) {
    const Eigen::Vector3d b = rot.initial_world_from_joint[static_cast<std::size_t>(term.slot)] * term.a;
    const T bt[3] = {T(b.x()), T(b.y()), T(b.z())};
    T out[3];
    ceres::AngleAxisRotatePoint(params[param_of_slot[static_cast<std::size_t>(term.slot)]], bt, out);
    x += Eigen::Matrix<T, 3, 1>(out[0], out[1], out[2]);
  }
  return x;
}
}  // namespace retarget_detail

// Pose: a mapped bone's world direction close to the source's. One block (delta of the bone's joint).
// Residual (3, dimensionless: about the angle in radians): sqrt(w) * (unit(R(delta) W0 a) - goal).
struct BoneDirectionCost {
  BoneDirectionCost(const RetargetFrameRotations* rotations, int slot, Eigen::Vector3d a, const Eigen::Vector3d* goal,
                    const double* weight)
      : rotations_(rotations), slot_(slot), a_(std::move(a)), goal_(goal), weight_(weight) {}
  template <typename T>
  bool operator()(const T* delta, T* residual) const {
    const Eigen::Vector3d b = rotations_->initial_world_from_joint[static_cast<std::size_t>(slot_)] * a_;
    const T bt[3] = {T(b.x()), T(b.y()), T(b.z())};
    T d[3];
    ceres::AngleAxisRotatePoint(delta, bt, d);
    using std::sqrt;
    const T norm = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const T s(std::sqrt(*weight_));
    for (int i = 0; i < 3; ++i) residual[i] = s * (d[i] / norm - T((*goal_)[i]));
    return true;
  }
  static ceres::CostFunction* Create(const RetargetFrameRotations* rotations, int slot, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d* goal, const double* weight) {
    return new ceres::AutoDiffCostFunction<BoneDirectionCost, 3, 3>(
        new BoneDirectionCost(rotations, slot, a, goal, weight));
  }

 private:
  const RetargetFrameRotations* rotations_;
  int slot_;
  Eigen::Vector3d a_;
  const Eigen::Vector3d* goal_;
  const double* weight_;
};



// Contacts, root and end effectors: a point at a goal. Residual (3, in body heights H):
// sqrt(w) * (x - goal) / H.
struct PointGoalCost {
  PointGoalCost(const RetargetFrameRotations* rotations, PointModel point, PointBlocks blocks,
                const Eigen::Vector3d* goal, const double* weight, double body_height)
      : rotations_(rotations), point_(std::move(point)), blocks_(std::move(blocks)), goal_(goal), weight_(weight),
        inv_height_(1.0 / body_height) {}
  template <typename T>
  bool operator()(T const* const* params, T* residual) const {
    if (*weight_ == 0.0) {  // an inactive contact: exactly 0, no derivative
      for (int i = 0; i < 3; ++i) residual[i] = T(0);
      return true;
    }
    const auto x = retarget_detail::point(point_, *rotations_, params, blocks_.param_of_slot, blocks_.root_param);
    const T s(std::sqrt(*weight_) * inv_height_);
    for (int i = 0; i < 3; ++i) residual[i] = s * (x[i] - T((*goal_)[i]));
    return true;
  }
  // The cost function and the blocks it takes (t, then delta of blocks.slots[k]).
  static ceres::CostFunction* Create(const RetargetFrameRotations* rotations, const PointModel& point,
                                     int slot_count, const Eigen::Vector3d* goal, const double* weight,
                                     double body_height, PointBlocks* blocks_out);

 private:
  const RetargetFrameRotations* rotations_;
  PointModel point_;
  PointBlocks blocks_;
  const Eigen::Vector3d* goal_;
  const double* weight_;
  double inv_height_;
};

// Floor: a foot point not below the floor. Residual (1, H): sqrt(w) * h(floor - up . x) / H, h a C1 hinge
// (0 above the floor, quadratic over the first 0.001 H below, then linear).
struct FloorCost {
  FloorCost(const RetargetFrameRotations* rotations, PointModel point, PointBlocks blocks, Eigen::Vector3d up,
            double floor, const double* weight, double body_height)
      : rotations_(rotations), point_(std::move(point)), blocks_(std::move(blocks)), up_(std::move(up)),
        floor_(floor), weight_(weight), height_(body_height) {}
  template <typename T>
  bool operator()(T const* const* params, T* residual) const {
    if constexpr (!std::is_same_v<T, double>) {  // above the floor: 0 with a zero gradient
      const retarget_detail::ScalarParams p(params, retarget_detail::block_count(blocks_));
      double r = 0;
      (*this)(p.get(), &r);
      if (r == 0.0) {
        residual[0] = T(0);
        return true;
      }
    }
    if (*weight_ == 0.0) {
      residual[0] = T(0);
      return true;
    }
    const auto x = retarget_detail::point(point_, *rotations_, params, blocks_.param_of_slot, blocks_.root_param);
    const T depth = (T(floor_) - x.dot(up_.cast<T>())) / T(height_);
    const double soft = 1e-3;
    T h(0);
    if (depth > T(soft)) h = depth - T(0.5 * soft);
    else if (depth > T(0)) h = depth * depth / T(2 * soft);
    residual[0] = T(std::sqrt(*weight_)) * h;
    return true;
  }
  static ceres::CostFunction* Create(const RetargetFrameRotations* rotations, const PointModel& point,
                                     int slot_count, const Eigen::Vector3d& up, double floor, const double* weight,
                                     double body_height, PointBlocks* blocks_out);

 private:
  const RetargetFrameRotations* rotations_;
  PointModel point_;
  PointBlocks blocks_;
  Eigen::Vector3d up_;
  double floor_;
  const double* weight_;
  double height_;
};

// Feasibility: the region penalty of one joint (region_penalty_residual, with the model's calibration
// of this rig in `options`) on the target's r3, r2, r1 and v, given relative to their lowest common
// ancestor (the residual is invariant to translation). Residual (1, radians): sqrt(w) * penalty in
// degrees * pi / 180.
struct FeasibilityCost {
  FeasibilityCost(const RetargetFrameRotations* rotations, std::array<PointModel, 4> points, PointBlocks blocks,
                  std::shared_ptr<const RegionDistanceField> field, RegionPenaltyOptions options, double weight)
      : rotations_(rotations), points_(std::move(points)), blocks_(std::move(blocks)), field_(std::move(field)),
        options_(options), sqrt_weight_(std::sqrt(weight)) {}
  template <typename T>
  bool operator()(T const* const* params, T* residual) const {
    using retarget_detail::point;
    if constexpr (!std::is_same_v<T, double>) {  // inside the region (plus margin): 0 with a zero gradient
      const retarget_detail::ScalarParams p(params, retarget_detail::block_count(blocks_));
      double r = 0;
      (*this)(p.get(), &r);
      if (r == 0.0) {
        residual[0] = T(0);
        return true;
      }
    }
    const auto x_r3 = point(points_[0], *rotations_, params, blocks_.param_of_slot, blocks_.root_param);
    const auto x_r2 = point(points_[1], *rotations_, params, blocks_.param_of_slot, blocks_.root_param);
    const auto x_r1 = point(points_[2], *rotations_, params, blocks_.param_of_slot, blocks_.root_param);
    const auto x_v = point(points_[3], *rotations_, params, blocks_.param_of_slot, blocks_.root_param);
    residual[0] = T(sqrt_weight_ * M_PI / 180.0) * region_penalty_residual(*field_, options_, x_r3, x_r2, x_r1, x_v);
    return true;
  }
  // points: r3, r2, r1, v. Throws Error for an empty field.
  static ceres::CostFunction* Create(const RetargetFrameRotations* rotations, const std::array<PointModel, 4>& points,
                                     int slot_count, std::shared_ptr<const RegionDistanceField> field,
                                     const RegionPenaltyOptions& options, double weight, PointBlocks* blocks_out);

 private:
  const RetargetFrameRotations* rotations_;
  std::array<PointModel, 4> points_;
  PointBlocks blocks_;
  std::shared_ptr<const RegionDistanceField> field_;
  RegionPenaltyOptions options_;
  double sqrt_weight_;
};

// Smoothness of a joint's correction across frames (frame by frame: the previous frames are fixed).
// Residuals (6, radians): sqrt(w_v) * (delta - delta_prev), sqrt(w_a) * (delta - 2 delta_prev + delta_prev2).
// The weights are read through pointers (0 across the cgspeed T-pose).
struct RotationSmoothnessCost {
  RotationSmoothnessCost(const Eigen::Vector3d* previous, const Eigen::Vector3d* previous2, const double* velocity_weight,
                         const double* acceleration_weight)
      : previous_(previous), previous2_(previous2), wv_(velocity_weight), wa_(acceleration_weight) {}
  template <typename T>
  bool operator()(const T* delta, T* residual) const {
    const T sv(std::sqrt(*wv_)), sa(std::sqrt(*wa_));
    for (int i = 0; i < 3; ++i) {
      residual[i] = sv * (delta[i] - T((*previous_)[i]));
      residual[3 + i] = sa * (delta[i] - T(2.0 * (*previous_)[i] - (*previous2_)[i]));
    }
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d* previous, const Eigen::Vector3d* previous2,
                                     const double* velocity_weight, const double* acceleration_weight) {
    return new ceres::AutoDiffCostFunction<RotationSmoothnessCost, 6, 3>(
        new RotationSmoothnessCost(previous, previous2, velocity_weight, acceleration_weight));
  }

 private:
  const Eigen::Vector3d *previous_, *previous2_;
  const double *wv_, *wa_;
};

// Smoothness of the root: its step from the previous frame close to the goal trajectory's step.
// Residual (3, H): sqrt(w) * ((t - t_prev) - step_goal) / H.
struct RootSmoothnessCost {
  RootSmoothnessCost(const Eigen::Vector3d* previous, const Eigen::Vector3d* step_goal, const double* weight,
                     double body_height)
      : previous_(previous), step_goal_(step_goal), weight_(weight), inv_height_(1.0 / body_height) {}
  template <typename T>
  bool operator()(const T* t, T* residual) const {
    const T s(std::sqrt(*weight_) * inv_height_);
    for (int i = 0; i < 3; ++i) residual[i] = s * (t[i] - T((*previous_)[i]) - T((*step_goal_)[i]));
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d* previous, const Eigen::Vector3d* step_goal,
                                     const double* weight, double body_height) {
    return new ceres::AutoDiffCostFunction<RootSmoothnessCost, 3, 3>(
        new RootSmoothnessCost(previous, step_goal, weight, body_height));
  }

 private:
  const Eigen::Vector3d *previous_, *step_goal_;
  const double* weight_;
  double inv_height_;
};

// A weak pull of a correction to zero (the initial, direction-exact solution). Residual (3, radians):
// sqrt(w) * delta.
struct CorrectionPriorCost {
  explicit CorrectionPriorCost(double weight) : sqrt_weight_(std::sqrt(weight)) {}
  template <typename T>
  bool operator()(const T* delta, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = T(sqrt_weight_) * delta[i];
    return true;
  }
  static ceres::CostFunction* Create(double weight) {
    return new ceres::AutoDiffCostFunction<CorrectionPriorCost, 3, 3>(new CorrectionPriorCost(weight));
  }

 private:
  double sqrt_weight_;
};

}  // namespace vtmotion
