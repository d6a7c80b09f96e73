#include "vtmotion/retarget_costs.hpp"

#include <algorithm>

#include "vtmotion/error.hpp"

namespace vtmotion {

namespace {
constexpr int kStride = 12;

template <typename Functor>
ceres::CostFunction* dynamic_cost(Functor* functor, const PointBlocks& blocks, int residuals) {
  auto* cost = new ceres::DynamicAutoDiffCostFunction<Functor, kStride>(functor);
  if (blocks.root_param >= 0) cost->AddParameterBlock(3);
  for (std::size_t k = 0; k < blocks.slots.size(); ++k) cost->AddParameterBlock(3);
  cost->SetNumResiduals(residuals);
  return cost;
}
}  // namespace

PointBlocks point_blocks(const std::vector<const PointModel*>& points, int slot_count) {
  PointBlocks b;
  b.param_of_slot.assign(static_cast<std::size_t>(slot_count), -1);
  bool root = false;
  for (const PointModel* p : points) {
    root |= p->uses_root;
    for (const PointTerm& t : p->terms)
      if (std::find(b.slots.begin(), b.slots.end(), t.slot) == b.slots.end()) b.slots.push_back(t.slot);
  }
  std::sort(b.slots.begin(), b.slots.end());
  int next = 0;
  if (root) b.root_param = next++;
  for (int s : b.slots) b.param_of_slot[static_cast<std::size_t>(s)] = next++;
  return b;
}

ceres::CostFunction* PointGoalCost::Create(const RetargetFrameRotations* rotations, const PointModel& point,
                                           int slot_count, const Eigen::Vector3d* goal, const double* weight,
                                           double body_height, PointBlocks* blocks_out) {
  PointBlocks blocks = point_blocks({&point}, slot_count);
  if (blocks_out) *blocks_out = blocks;
  return dynamic_cost(new PointGoalCost(rotations, point, blocks, goal, weight, body_height), blocks, 3);
}

ceres::CostFunction* FloorCost::Create(const RetargetFrameRotations* rotations, const PointModel& point,
                                       int slot_count, const Eigen::Vector3d& up, double floor, const double* weight,
                                       double body_height, PointBlocks* blocks_out) {
  PointBlocks blocks = point_blocks({&point}, slot_count);
  if (blocks_out) *blocks_out = blocks;
  return dynamic_cost(new FloorCost(rotations, point, blocks, up, floor, weight, body_height), blocks, 1);
}

ceres::CostFunction* FeasibilityCost::Create(const RetargetFrameRotations* rotations,
                                             const std::array<PointModel, 4>& points, int slot_count,
                                             std::shared_ptr<const RegionDistanceField> field,
                                             const RegionPenaltyOptions& options, double weight,
                                             PointBlocks* blocks_out) {
  if (!field || field->empty()) throw Error("feasibility cost: empty region field");
  PointBlocks blocks = point_blocks({&points[0], &points[1], &points[2], &points[3]}, slot_count);
  if (blocks_out) *blocks_out = blocks;
  return dynamic_cost(new FeasibilityCost(rotations, points, blocks, std::move(field), options, weight), blocks, 1);
}

}  // namespace vtmotion
