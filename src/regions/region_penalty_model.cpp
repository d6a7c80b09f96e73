// Distance fields built from feasible regions, for every joint of a model: lazily, per joint, optionally
// through a folder of cache files.
#include <algorithm>
#include <atomic>
#include <cctype>
#include <mutex>

#include "vtmotion/error.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/region_penalty.hpp"

namespace vtmotion {

RegionDistanceField::RegionDistanceField(const FeasibleRegion& region, const RegionDistanceFieldOptions& options)
    : RegionDistanceField(region.inside(), region.zeta_bins(), region.omega_bins(), region.bin_deg(), options) {}

struct RegionPenaltyModel::State {
  struct Slot {
    std::string joint;
    std::once_flag once;
    std::shared_ptr<const RegionDistanceField> field;  // null: empty region
  };
  RegionModel model;
  FeasibleRegionOptions region_options;
  RegionDistanceFieldOptions field_options;
  std::filesystem::path cache_folder;
  std::size_t slot_count = 0;
  std::unique_ptr<Slot[]> slots;
  std::once_flag all_once;
  std::vector<std::pair<std::string, std::shared_ptr<const RegionDistanceField>>> all;
  std::atomic<int> built{0}, cached{0};

  // Joint names are model keys, not paths: anything but letters, digits, '-' and '_' becomes '_'.
  std::filesystem::path cache_file(const std::string& joint) const {
    std::string name = joint;
    for (char& c : name)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_')) c = '_';
    return cache_folder / (name + ".field");
  }

  std::shared_ptr<const RegionDistanceField> make(const JointHistogram& h) {
    if (h.total() == 0) return nullptr;
    const FeasibleRegion region(h, model, region_options);
    if (region.inside_cell_count() == 0) return nullptr;
    if (!cache_folder.empty()) {
      const std::filesystem::path file = cache_file(h.joint);
      if (auto f = read_cached_distance_field(file, region.inside(), region.zeta_bins(), region.omega_bins(),
                                              region.bin_deg(), field_options)) {
        ++cached;
        return std::make_shared<const RegionDistanceField>(std::move(*f));
      }
      auto f = std::make_shared<const RegionDistanceField>(region, field_options);
      ++built;
      write_cached_distance_field(file, *f);  // best effort: a read-only folder just means no cache
      return f;
    }
    ++built;
    return std::make_shared<const RegionDistanceField>(region, field_options);
  }

  const std::shared_ptr<const RegionDistanceField>& get(std::size_t k) {
    Slot& s = slots[k];
    std::call_once(s.once, [&] { s.field = make(model.joints[k]); });
    return s.field;
  }
};

RegionPenaltyModel::RegionPenaltyModel(const RegionModel& model, const FeasibleRegionOptions& region_options,
                                       const RegionDistanceFieldOptions& field_options,
                                       const std::filesystem::path& cache_folder)
    : state_(std::make_shared<State>()) {
  State& s = *state_;
  s.model = model;
  s.region_options = region_options;
  s.field_options = field_options;
  s.cache_folder = cache_folder;
  s.slot_count = model.joints.size();
  s.slots = std::make_unique<State::Slot[]>(s.slot_count);
  for (std::size_t k = 0; k < s.slot_count; ++k) s.slots[k].joint = model.joints[k].joint;
}

std::shared_ptr<const RegionDistanceField> RegionPenaltyModel::find(const std::string& joint) const {
  if (!state_) return nullptr;
  for (std::size_t k = 0; k < state_->slot_count; ++k)
    if (state_->slots[k].joint == joint) return state_->get(k);
  return nullptr;
}

const std::vector<std::pair<std::string, std::shared_ptr<const RegionDistanceField>>>& RegionPenaltyModel::fields() const {
  static const std::vector<std::pair<std::string, std::shared_ptr<const RegionDistanceField>>> none;
  if (!state_) return none;
  State& s = *state_;
  std::call_once(s.all_once, [&] {
    for (std::size_t k = 0; k < s.slot_count; ++k)
      if (const auto& f = s.get(k)) s.all.emplace_back(s.slots[k].joint, f);
  });
  return s.all;
}

int RegionPenaltyModel::built_count() const { return state_ ? state_->built.load() : 0; }
int RegionPenaltyModel::cached_count() const { return state_ ? state_->cached.load() : 0; }

}  // namespace vtmotion
