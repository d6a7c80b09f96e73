#pragma once
// Learned (zeta, omega) histograms per joint and the feasible regions defined from them.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace vtmotion {

// One joint's histogram: zeta in [0, 180] on rows, omega in [0, 360) on columns (wrapping).
struct JointHistogram {
  std::string joint;               // canonical name where the rig is mapped, else the rig's name
  std::array<std::string, 3> refs;  // same naming
  bool buildable = false;
  std::vector<std::uint64_t> counts;  // zeta_bins * omega_bins, row-major: counts[z * omega_bins + w]
  std::uint64_t total() const;
};

struct ModelProvenance {
  std::vector<std::string> inputs;  // files learned from
  std::uint64_t frames = 0;
  std::uint64_t files_failed = 0;
  std::string date;                 // ISO 8601
  std::string tool_version;
};

class RegionModel {
 public:
  static constexpr int kFormatVersion = 1;
  explicit RegionModel(double bin_deg = 2.0);

  double bin_deg() const { return bin_deg_; }
  int zeta_bins() const { return zeta_bins_; }
  int omega_bins() const { return omega_bins_; }
  int zeta_bin(double zeta_deg) const;   // clamps 180 into the last row
  int omega_bin(double omega_deg) const;  // wraps

  std::string profile;  // rig profile the joint names came from
  ModelProvenance provenance;
  std::vector<JointHistogram> joints;

  JointHistogram* find(const std::string& joint);
  const JointHistogram* find(const std::string& joint) const;
  JointHistogram& get_or_add(const std::string& joint, const std::array<std::string, 3>& refs, bool buildable);
  // Adds counts of another model with the same bin size; throws Error otherwise.
  void merge(const RegionModel& other);
};

// JSON file format (documented in constraints/README.md). Throws ParseError on bad files.
void write_region_model(const RegionModel& model, const std::filesystem::path& path);
std::string region_model_to_json(const RegionModel& model);
RegionModel read_region_model(const std::filesystem::path& path);
RegionModel region_model_from_json(const std::string& text, const std::string& file_name);

struct FeasibleRegionOptions {
  double mass = 0.995;          // share of the smoothed mass kept
  double smoothing_deg = 2.0;   // Gaussian kernel on the sphere (angular standard deviation)
};

// The feasible region of one joint: cells of the (zeta, omega) grid.
class FeasibleRegion {
 public:
  FeasibleRegion() = default;
  FeasibleRegion(const JointHistogram& h, const RegionModel& model, const FeasibleRegionOptions& options = {});
  bool contains(double zeta_deg, double omega_deg) const;
  // Angular distance (degrees, on the sphere) from the direction (zeta, omega) to the nearest
  // inside cell; 0 when inside.
  double distance_outside_deg(double zeta_deg, double omega_deg) const;
  double share_of_square() const;  // share of plot cells inside
  double share_of_sphere() const;  // share of sphere area inside (cells weighted by their area)
  int zeta_bins() const { return zeta_bins_; }
  int omega_bins() const { return omega_bins_; }
  double bin_deg() const { return bin_deg_; }
  const std::vector<std::uint8_t>& inside() const { return inside_; }  // zeta_bins * omega_bins
  const std::vector<double>& smoothed() const { return smoothed_; }    // smoothed counts, same layout

 private:
  int zeta_bins_ = 0, omega_bins_ = 0;
  double bin_deg_ = 2.0;
  std::vector<std::uint8_t> inside_;
  std::vector<double> smoothed_;
};

}  // namespace vtmotion
