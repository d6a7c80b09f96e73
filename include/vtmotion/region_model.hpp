#pragma once
// Learned (zeta, omega) histograms per joint and the feasible regions defined from them.
#include <array>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "vtmotion/error.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion {

// How far a joint's feasible region reaches beyond the cells its counts make dense (format version 2):
// the region cut from the histogram (the "core") is widened to every cell within zeta_deg rows and
// omega_deg columns (omega wrapping) of a core cell. Fitted when learning by leave-one-subject-out
// (fit_region_tolerance): the widening the regions of the other people needed to hold each held-out
// person. 0, 0 = the core alone (the paper's regions; version-1 models).
struct RegionTolerance {
  double zeta_deg = 0.0, omega_deg = 0.0;
  bool empty() const { return zeta_deg <= 0.0 && omega_deg <= 0.0; }
  bool operator==(const RegionTolerance&) const = default;
};

// One joint's histogram: zeta in [0, 180] on rows, omega in [0, 360) on columns (wrapping).
struct JointHistogram {
  std::string joint;               // canonical name where the rig is mapped, else the rig's name
  std::array<std::string, 3> refs;  // same naming
  bool buildable = false;
  std::vector<std::uint64_t> counts;  // zeta_bins * omega_bins, row-major: counts[z * omega_bins + w]
  RegionTolerance tolerance;          // widening of the region beyond its core (see above)
  std::uint64_t total() const;
};

// How a model's tolerances were fitted ("" method = none).
struct ToleranceFit {
  std::string method;                // kToleranceMethod, or "" (no tolerance: the paper's regions)
  double share = 0;                  // share of a held-out person's joint-frames the widened region must hold
  double subject_share = 0;          // share of the held-out people that must reach `share`
  double mass = 0, smoothing_deg = 0;  // the region options the core was cut with
  std::vector<std::string> subjects;   // the people (file-name prefix before '_') learned from
};
inline constexpr const char* kToleranceMethod = "leave-one-subject-out-1";

struct ModelProvenance {
  std::vector<std::string> inputs;  // files learned from
  std::uint64_t frames = 0;
  std::uint64_t files_failed = 0;
  std::string date;                 // ISO 8601
  std::string tool_version;
  std::uint64_t files = 0;          // files learned from successfully (added; inputs may be a subset after merges)
};

class RegionModel {
 public:
  // Version 2 adds per-joint tolerances ("tolerance") and the model's "tolerance_fit"; models without
  // tolerances are still written as version 1, and both versions are read.
  // 3: the model names its reference table ("reference_table"); 2: tolerances; 1: counts alone.
  static constexpr int kFormatVersion = 3;
  explicit RegionModel(double bin_deg = 2.0);

  double bin_deg() const { return bin_deg_; }
  int zeta_bins() const { return zeta_bins_; }
  int omega_bins() const { return omega_bins_; }
  int zeta_bin(double zeta_deg) const;   // clamps 180 into the last row (and < 0 into row 0); -1 for NaN/inf
  int omega_bin(double omega_deg) const;  // wraps; -1 for NaN/inf
  // Adds one observation; returns false (adding nothing) when zeta or omega is not finite, except
  // that a NaN omega (undefined on the axis) with zeta in the first or last row is the pole and is
  // counted in column 0 of that row (as FeasibleRegion::contains treats it).
  bool add(JointHistogram& h, double zeta_deg, double omega_deg) const;

  std::string profile;  // rig profile the joint names came from
  // The reference table the joints' frames follow ("conditioned" or "paper", vector_torsion.hpp), for
  // people; what check and the others measure is each joint's own `refs`. "" in models of versions 1 and
  // 2, which all follow the paper's Table I.
  std::string reference_table;
  // How the angles were measured: "" = Table I frames as they are (the paper), or kRestCalibrationName
  // (rest_calibration.hpp): trunk frames rotated onto the canonical rig's. check and plot --overlay
  // measure a motion the way its model was learned.
  std::string calibration;
  ModelProvenance provenance;
  ToleranceFit tolerance_fit;
  // A deque, so the references get_or_add returns stay valid while more joints are added.
  std::deque<JointHistogram> joints;

  JointHistogram* find(const std::string& joint);
  const JointHistogram* find(const std::string& joint) const;
  JointHistogram& get_or_add(const std::string& joint, const std::array<std::string, 3>& refs, bool buildable);
  // Adds counts of another model with the same bin size; throws Error otherwise (also when a joint's
  // references differ). Joints new to this model are appended in the other's order; provenance adds up
  // (inputs concatenated), profiles are joined as a sorted comma-separated set. Calibrations must agree
  // unless this model is still empty (no joints, no frames), which takes the other's. Tolerances cannot
  // be refitted without per-person counts: a joint keeps the larger tolerance of the two (per angle),
  // and the fit's subjects are joined (a merged model's tolerance is conservative, not refitted).
  void merge(const RegionModel& other);

 private:
  double bin_deg_ = 2.0;
  int zeta_bins_ = 90, omega_bins_ = 180;
};

// The largest model this program learns, writes, merges or reads: joints * zeta_bins * omega_bins cells at
// most 2^26 (512 MB of counts; a guard against hostile files, and against runs that cannot finish).
inline constexpr std::uint64_t kMaxModelCells = std::uint64_t{1} << 26;
// Thrown when a model would exceed kMaxModelCells (learning stops at once instead of skipping files).
class ModelSizeError : public Error {
 public:
  using Error::Error;
};
// The smallest bin size (degrees; 180 / n for an integer n, a multiple of 0.001) for a model of `joints`
// joints within kMaxModelCells; 18 joints (the paper's) allow 0.144 degrees.
double smallest_bin_deg(std::size_t joints);
// Throws ModelSizeError, naming the smallest bin allowed, when `joints` joints of `bin_deg` cells exceed
// kMaxModelCells.
void check_model_size(double bin_deg, std::size_t joints);

// Geometry of the (zeta, omega) grid with cells of `bin_deg` degrees (180 / bin_deg rows, 360 / bin_deg
// columns; cell (z, w) covers zeta in [z*bin, (z+1)*bin], omega in [w*bin, (w+1)*bin)).
// Area of a cell of row z on the unit sphere (steradians): bin_rad * (cos(z*bin) - cos((z+1)*bin)).
double cell_area_sr(double bin_deg, int zeta_row);
// Great-circle angle (degrees) between the directions with spherical coordinates (zeta1, omega1) and
// (zeta2, omega2) (zeta is a polar angle, omega an azimuth); haversine form, exact near 0.
double angular_distance_deg(double zeta1_deg, double omega1_deg, double zeta2_deg, double omega2_deg);

// The model commands use when none is given: $VTMOTION_MODEL if set (returned even if missing, so the
// error names it), else the first existing of <exe dir>/../constraints/default-model.json,
// <exe dir>/constraints/default-model.json, <exe dir>/../share/vtmotion/default-model.json and the
// source tree's constraints/default-model.json (compile definition). `executable` defaults to
// /proc/self/exe. nullopt when none exists. For the paper's Table I (ReferenceTable::paper) the same
// places hold paper-model.json, the shipped model learned in Table I's frames ($VTMOTION_MODEL is not used).
std::optional<std::filesystem::path> default_model_path(const std::filesystem::path& executable = {},
                                                        ReferenceTable table = ReferenceTable::conditioned);
// read_region_model(default_model_path()); throws Error naming the places searched when there is none.
RegionModel read_default_model(ReferenceTable table = ReferenceTable::conditioned);

// JSON file format (documented in constraints/README.md). Throws ParseError on bad files.
void write_region_model(const RegionModel& model, const std::filesystem::path& path);
std::string region_model_to_json(const RegionModel& model);
RegionModel read_region_model(const std::filesystem::path& path);
RegionModel region_model_from_json(const std::string& text, const std::string& file_name);

struct FeasibleRegionOptions {
  double mass = 0.995;          // share of the smoothed mass kept
  double smoothing_deg = 2.0;   // Gaussian kernel on the sphere (angular standard deviation)
  bool tolerance = true;        // widen the core by the joint's RegionTolerance (false: the core alone)
};

// The feasible region of one joint: cells of the (zeta, omega) grid.
class FeasibleRegion {
 public:
  FeasibleRegion() = default;
  // The core (highest-density cells) of h's counts, widened by h.tolerance when options.tolerance.
  FeasibleRegion(const JointHistogram& h, const RegionModel& model, const FeasibleRegionOptions& options = {});
  // Whether the cell holding (zeta, omega) is inside. A NaN omega (undefined: on the axis, or a frame
  // below kUndefinedFrameDeg) is judged on zeta alone: inside when any cell of zeta's row is.
  bool contains(double zeta_deg, double omega_deg) const;
  // Angular distance (degrees, on the sphere) from the direction (zeta, omega) to the nearest
  // inside cell; 0 when inside.
  // Precisely: max(0, min over inside cells of the great-circle angle to the cell centre - bin/2);
  // +infinity when the region is empty; NaN for a NaN zeta. A NaN omega is judged on zeta alone: the
  // distance along the meridian to the nearest row holding an inside cell.
  double distance_outside_deg(double zeta_deg, double omega_deg) const;
  // Signed: -(distance to the nearest outside cell centre - bin/2, at least 0) inside, distance_outside_deg
  // outside. (Added for solvers; piecewise smooth, not differentiable on cell borders.)
  double signed_distance_deg(double zeta_deg, double omega_deg) const;
  int inside_cell_count() const { return inside_count_; }
  double density_threshold() const { return threshold_; }  // smallest density (smoothed count / sr) kept
  double mass() const { return mass_; }                    // total smoothed mass (= histogram total)
  double share_of_square() const;  // share of plot cells inside
  double share_of_sphere() const;  // share of sphere area inside (cells weighted by their area)
  int zeta_bins() const { return zeta_bins_; }
  int omega_bins() const { return omega_bins_; }
  double bin_deg() const { return bin_deg_; }
  const std::vector<std::uint8_t>& inside() const { return inside_; }  // zeta_bins * omega_bins
  // The cells before widening (equal to inside() without a tolerance), and the tolerance applied.
  const std::vector<std::uint8_t>& core_inside() const { return core_.empty() ? inside_ : core_; }
  const RegionTolerance& tolerance() const { return tolerance_; }
  double core_share_of_sphere() const;
  const std::vector<double>& smoothed() const { return smoothed_; }    // smoothed counts, same layout

 private:
  int zeta_bins_ = 0, omega_bins_ = 0;
  double bin_deg_ = 2.0;
  std::vector<std::uint8_t> inside_;
  std::vector<std::uint8_t> core_;  // empty when no tolerance was applied
  RegionTolerance tolerance_;
  std::vector<double> smoothed_;
  int inside_count_ = 0;
  double threshold_ = 0, mass_ = 0;
  // Per zeta row: sorted omega columns of inside cells and of outside cells (nearest-cell queries).
  std::vector<std::vector<int>> inside_cols_, outside_cols_;
  double nearest_deg(double zeta_deg, double omega_deg, bool want_inside) const;
};

// Smoothing alone (the first step of FeasibleRegion): counts (zeta_bins * omega_bins, row-major) spread
// with a Gaussian kernel of angular standard deviation sigma_deg on the sphere, truncated at 3 sigma;
// each cell's count is shared among cells in proportion to kernel(distance between centres) * cell area,
// normalised so the total is preserved. sigma_deg <= 0 copies the counts.
std::vector<double> smooth_on_sphere(const std::vector<std::uint64_t>& counts, double bin_deg, double sigma_deg);

// ---- Tolerances (regions that hold for people the model has not seen)

// `inside` widened to every cell within zeta_cells rows and omega_cells columns (circular) of an inside
// cell; rows do not wrap over the poles.
std::vector<std::uint8_t> widen_region(const std::vector<std::uint8_t>& inside, int zeta_bins, int omega_bins,
                                       int zeta_cells, int omega_cells);

struct ToleranceFitOptions {
  double share = 0.998;         // of a held-out person's joint-frames inside the widened region
  double subject_share = 0.8;   // of the held-out people reaching `share` (the rest: motions nobody else made)
  double max_zeta_deg = 20.0;   // search limits
  double max_omega_deg = 180.0;
  int min_subjects = 3;         // fewer people: no tolerance
};

// What the fit found for one joint.
struct ToleranceFitResult {
  RegionTolerance tolerance;
  int subjects = 0;          // people with counts for this joint
  int subjects_reached = 0;  // held-out people holding `share` with this tolerance
  double core_share_of_sphere = 0, share_of_sphere = 0;  // the pooled region before and after widening
};

// Leave-one-subject-out: for each person s, the core region of everybody else's counts; the tolerance
// (a multiple of the bin in each angle) is the one of smallest widened area on the sphere (of the core
// of all counts) for which at least subject_share of the people have at least `share` of their counts
// inside the widened core of the others. subject_counts: one histogram per person (model grid layout).
ToleranceFitResult fit_region_tolerance(const std::vector<std::vector<std::uint64_t>>& subject_counts, const RegionModel& grid,
                                        const FeasibleRegionOptions& region = {}, const ToleranceFitOptions& options = {});

// Fits every joint of `pooled` (the sum of `per_subject`, the models of one person each, with the
// subjects' names) and records the fit in pooled.tolerance_fit. Returns the per-joint results in
// pooled's joint order.
std::vector<ToleranceFitResult> fit_model_tolerances(RegionModel& pooled, const std::vector<RegionModel>& per_subject,
                                                     const std::vector<std::string>& subject_names,
                                                     const FeasibleRegionOptions& region = {},
                                                     const ToleranceFitOptions& options = {});

}  // namespace vtmotion
