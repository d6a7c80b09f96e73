// Distance fields built from feasible regions, for every joint of a model.
#include <algorithm>

#include "vtmotion/error.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/region_penalty.hpp"

namespace vtmotion {

RegionDistanceField::RegionDistanceField(const FeasibleRegion& region, const RegionDistanceFieldOptions& options)
    : RegionDistanceField(region.inside(), region.zeta_bins(), region.omega_bins(), region.bin_deg(), options) {}

RegionPenaltyModel::RegionPenaltyModel(const RegionModel& model, const FeasibleRegionOptions& region_options,
                                       const RegionDistanceFieldOptions& field_options) {
  for (const JointHistogram& h : model.joints) {
    if (h.total() == 0) continue;
    const FeasibleRegion region(h, model, region_options);
    if (region.inside_cell_count() == 0) continue;
    fields_.emplace_back(h.joint, std::make_shared<const RegionDistanceField>(region, field_options));
  }
}

std::shared_ptr<const RegionDistanceField> RegionPenaltyModel::find(const std::string& joint) const {
  const auto it = std::find_if(fields_.begin(), fields_.end(), [&](const auto& f) { return f.first == joint; });
  return it == fields_.end() ? nullptr : it->second;
}

}  // namespace vtmotion
