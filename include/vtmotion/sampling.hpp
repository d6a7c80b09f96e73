#pragma once
// Random postures from the feasible regions (DOMAIN.md section 5; the paper's Section V question): every
// analysed joint's (zeta, omega) drawn from its learned density, the joint placed from its three reference
// joints with the skeleton's own bone lengths, the positions turned into Euler angles in the skeleton's
// channel orders (pose_from_positions.hpp), and postures that leave a region on any joint (measured the
// way `check` measures them) or intersect themselves (capsules around the bones) redrawn. Baselines:
// uniform random Euler angles and per-channel Euler boxes. Deterministic for a seed: our own generator
// (xoshiro256**) and our own uniform-to-double conversion, never the standard library's distributions.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vtmotion/bvh.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/pose_from_positions.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/rest_calibration.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion {

// ---- Random numbers, identical on every machine.

// splitmix64 (Steele, Lea, Flood 2014): seeds the main generator.
std::uint64_t splitmix64(std::uint64_t& state);

// xoshiro256** (Blackman and Vigna 2018).
class SampleRandom {
 public:
  explicit SampleRandom(std::uint64_t seed = 0);
  // The stream of item `index` of a run seeded with `seed` (independent streams, so a posture's draws do
  // not depend on how many draws the postures before it needed).
  SampleRandom(std::uint64_t seed, std::uint64_t index);
  std::uint64_t next();
  // Uniform in [0, 1): the top 53 bits times 2^-53.
  double uniform();
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal (Box-Muller on two uniform() draws).
  double normal();

 private:
  std::array<std::uint64_t, 4> s_{};
};

// ---- Drawing (zeta, omega) from a joint's learned density.

// A region's cells with probability proportional to their smoothed count (cells outside the region never),
// and a point uniform on the sphere inside the drawn cell.
class RegionDensity {
 public:
  RegionDensity() = default;
  // power: cells weigh smoothed count^power (1: the learned density; above 1 favours the dense middle).
  explicit RegionDensity(const FeasibleRegion& region, double power = 1.0);
  bool empty() const { return cells_.empty(); }
  // Draws (degrees). Precondition: !empty().
  void draw(SampleRandom& random, double& zeta_deg, double& omega_deg) const;
  // The same, with each cell's probability also multiplied by exp(-d^2 / (2 sigma^2)), d the angle
  // between the cell centre and (near_zeta, near_omega): a draw near a given direction (random motions).
  // Falls back to draw() when every weight underflows.
  void draw_near(SampleRandom& random, double near_zeta_deg, double near_omega_deg, double sigma_deg, double& zeta_deg,
                 double& omega_deg) const;

 private:
  std::vector<int> cells_;         // z * omega_bins + w of cells with a positive weight
  std::vector<double> cumulative_;  // cumulative weights, last = total
  std::vector<double> weight_;
  int omega_bins_ = 0;
  double bin_deg_ = 2.0;
  void point_in_cell(SampleRandom& random, int cell, double& zeta_deg, double& omega_deg) const;
};

// ---- Self-intersection: capsules around the bones.

// Capsules around canonical bones (radius relative to the body height H): trunk Hips-Spine1 and Spine1-Neck
// 0.075 H, head (Neck-Head) 0.05 H, upper arms 0.03 H, forearms 0.025 H, thighs 0.04 H, shins 0.03 H,
// feet 0.025 H. Pairs tested: a forearm or hand against the trunk, the two arms against each other, the
// two legs against each other (thighs, shins and feet), an arm against a leg below the knee. A pair
// intersects when the segments come closer than `overlap` times the summed radii (default 0.5: the
// capsules overlap by half, not just touch, since a hand on a belly or crossed ankles touch).
struct CapsuleOptions {
  double overlap = 0.5;
};
struct Capsule {
  std::string name;  // "LeftForeArm" (the bone ending at that joint)
  int from = -1, to = -1;  // skeleton joints
  double radius = 0;       // file units
};
struct CapsulePair {
  int a = -1, b = -1;  // indices into capsules
};
class CapsuleBody {
 public:
  CapsuleBody() = default;
  // Throws Error when the legs, spine or head are not mapped (body_measures).
  CapsuleBody(const Skeleton& skeleton, const HumanoidMapping& mapping, const CapsuleOptions& options = {});
  // The first intersecting pair ("LeftForeArm/trunk"), or nullopt. positions: one per skeleton joint.
  std::optional<std::string> intersection(const Eigen::Vector3d* positions) const;
  const std::vector<Capsule>& capsules() const { return capsules_; }
  const std::vector<CapsulePair>& pairs() const { return pairs_; }

 private:
  std::vector<Capsule> capsules_;
  std::vector<CapsulePair> pairs_;
  double overlap_ = 0.5;
};
// Distance between segments [p0, p1] and [q0, q1] (exact, also for parallel or degenerate segments).
double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                        const Eigen::Vector3d& q1);

// ---- Baselines.

enum class SampleMethod : unsigned char { uniform, box, vt };
std::optional<SampleMethod> parse_sample_method(std::string_view text);
std::string_view to_string(SampleMethod m);

// Per motion channel of a skeleton: the rotation range a baseline draws from (degrees). Position channels
// are not drawn.
struct ChannelBox {
  std::vector<double> lo, hi;  // skeleton.channel_count() values
  std::vector<char> known;     // per channel: a range was found (else uniform [-180, 180))
  std::string source;          // "training data (N files, F frames)", "ASF limits"
  // ASF limits (channel_box_from_asf): per skeleton joint named as an ASF bone, the bone's axis rotation C
  // and its rotation dofs' limits; the draw is M = Rz(rz) Ry(ry) Rx(rx) with each dof uniform in its limits
  // (infinite bounds: [-180, 180]), written as the joint's local rotation C M C^-1 in its channel order.
  struct AsfJoint {
    int joint = -1;
    Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();
    std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};  // rx, ry, rz (0, 0 for a missing dof)
  };
  std::vector<AsfJoint> asf;
};
// The minimum and maximum of each rotation channel over motions on rigs that have joints of the same
// names and channels (matched by joint name and channel axis; other joints stay unknown). Throws Error when
// no channel of the skeleton is found in the motions.
ChannelBox channel_box_from_motions(const Skeleton& skeleton, const std::vector<const MotionFile*>& motions);
// The ASF `limits` of the bones of an ASF skeleton (joints matched by bone name: the skeleton read from that
// ASF with its AMC). Throws Error when no joint is an ASF bone with rotation dofs.
struct AsfSkeleton;
ChannelBox channel_box_from_asf(const Skeleton& skeleton, const AsfSkeleton& asf);
// Uniform [-180, 180) on every rotation channel (the uniform baseline's box).
ChannelBox uniform_channel_box(const Skeleton& skeleton);

// ---- The sampler.

struct SampleOptions {
  SampleMethod method = SampleMethod::vt;
  std::uint64_t seed = 1;
  FeasibleRegionOptions region;  // the regions postures must stay inside (check's defaults)
  CapsuleOptions capsules;
  bool reject_outside = true;           // redraw postures with a joint outside its region
  bool reject_self_intersection = true;  // redraw self-intersecting postures
  int max_attempts = 1000;              // per posture; the last attempt is kept (and counted) when none passes
  bool feet_on_floor = true;            // lowest foot point (joints and End Sites below the ankles) on the floor
  bool random_heading = false;          // turn each posture about the up axis by a random angle
  const RigProfile* profile = nullptr;  // force the skeleton's rig profile
  // Joints taken from a given posture instead of drawn (canonical names; see keep_group_joints), with
  // that posture: its own skeleton and channel values (any mapped rig).
  std::vector<std::string> keep;
  const MotionFile* keep_pose = nullptr;
  int keep_frame = 0;
  const ChannelBox* box = nullptr;  // method box: the ranges (required)
  // Rounds of placing the drawn angles again from the references the channels reached (rigs that carry
  // placed joints rigidly); 0 = fit once.
  int fit_rounds = 8;
  // Cells are drawn with probability proportional to smoothed count^density_power: 1 is the learned density
  // (DOMAIN 5); 2 or 3 keeps draws nearer the most common angles (more typical, less diverse postures).
  double density_power = 1.0;
};

// "legs", "arms", "spine" (Spine, Spine1, Neck, Head), "left-leg", "right-leg", "left-arm", "right-arm", or a
// canonical joint name; comma-separated. Throws Error naming the groups for an unknown name.
std::vector<std::string> keep_group_joints(const std::string& spec);

// Why an attempt was redrawn, counted per run.
struct SampleCounts {
  long long postures = 0;
  long long attempts = 0;        // postures drawn, kept or redrawn
  long long accepted_first = 0;  // postures whose first attempt passed
  long long exhausted = 0;       // postures that never passed (the last attempt is kept)
  std::map<std::string, long long> outside;            // joint -> attempts redrawn with it outside
  std::map<std::string, long long> self_intersection;  // pair -> attempts redrawn
  long long degenerate = 0;                            // a reference frame collapsed
  void add(const SampleCounts& other);
};

// The verdict on one posture (channel values of the sampler's skeleton).
struct PostureVerdict {
  std::vector<std::string> outside;         // model joints outside their regions
  std::optional<std::string> intersection;  // first self-intersecting capsule pair
  bool degenerate = false;                  // some angle undefined
  bool ok() const { return outside.empty() && !intersection && !degenerate; }
};

class PostureSampler {
 public:
  // `skeleton_file` gives the hierarchy, offsets and channel orders; its motion (frame 0) only supplies a
  // standing reference posture when the rest pose is not one (CC_Base, Bandai Namco). `model` is needed
  // for method vt, for rejecting outside postures and for kept joints (it may be null for uniform/box with
  // reject_outside false). Throws Error for a skeleton that is not a mapped humanoid, a model none of whose
  // joints the skeleton has, a missing box, an unusable kept posture.
  PostureSampler(const MotionFile& skeleton_file, const RegionModel* model, const SampleOptions& options);

  const Skeleton& skeleton() const { return skeleton_; }
  const HumanoidMapping& mapping() const { return mapping_; }
  // Model joints measured on this skeleton, in model order, and which of them are drawn (the others are
  // verified only).
  const std::vector<ModelJoint>& joints() const { return joints_; }
  const std::vector<char>& drawn() const { return drawn_; }
  const RestCalibration& calibration() const { return calibration_; }
  const CapsuleBody& capsules() const { return capsules_; }
  double body_height() const { return body_height_; }
  const Eigen::Vector3d& up() const { return up_; }

  // Method vt, before the Euler conversion: world positions of the landmarks (placed joints) for one draw;
  // the other entries keep the reference posture's values. false when a reference frame collapsed.
  bool draw_positions(SampleRandom& random, std::vector<Eigen::Vector3d>& positions) const;
  // Per model joint of joints(), (zeta, omega) of a posture given as world positions, calibrated the way the
  // model was learned (NaN where undefined).
  void measure(const Eigen::Vector3d* positions, double* zeta_deg, double* omega_deg) const;
  // The verdict on world positions (one per skeleton joint): every region and capsule pair, whatever the
  // reject_* options (which only decide what sample() redraws).
  PostureVerdict judge_positions(const Eigen::Vector3d* positions) const;
  // The verdict on channel values (forward kinematics, then judge_positions).
  PostureVerdict judge(const double* channels) const;

  // One posture: channel values (skeleton().channel_count()) that pass the checks, or the last attempt
  // after max_attempts. Counts are added to `counts`. Thread-safe (const).
  void sample(SampleRandom& random, double* channels, SampleCounts& counts) const;
  // `count` postures, one per frame; posture i uses the stream SampleRandom(seed, i), so the result is the
  // same for any thread count. progress(done, total) is called from the calling thread.
  Motion sample_postures(int count, SampleCounts& counts, int threads = 1,
                         const std::function<void(int, int)>& progress = {}) const;

  // Per joint of joints(): drawn angles (joints not drawn are left as they are).
  void draw_angles(SampleRandom& random, double* zeta_deg, double* omega_deg) const;
  // The same near given angles: each drawn joint from its density times a Gaussian (sigma_deg) around
  // (near_zeta[k], near_omega[k]) (random motions); kept joints keep their angles.
  void draw_angles_near(SampleRandom& random, const double* near_zeta, const double* near_omega, double sigma_deg,
                        double* zeta_deg, double* omega_deg) const;
  // The lowest foot point (a joint at or below an ankle, or one of their End Sites): an id and its world
  // position. false without feet.
  bool support_point(const double* channels, int& id, Eigen::Vector3d& at) const;
  // The world position of foot point `id` (as support_point numbers them).
  Eigen::Vector3d foot_point(const double* channels, int id) const;
  // Places the drawn joints, in placing order, from the references in x. false: a frame collapsed.
  bool place_drawn(const double* zeta_deg, const double* omega_deg, std::vector<Eigen::Vector3d>& x) const;
  // Channels for drawn angles placed in x (x is updated to what the channels reach between rounds), feet on
  // the floor when asked.
  bool realize(const double* zeta_deg, const double* omega_deg, std::vector<Eigen::Vector3d>& x, const double* previous,
               double* channels) const;
  void turn_heading(double angle_rad, std::vector<Eigen::Vector3d>& x) const;
  // Turns world positions of the landmarks into channel values (previous: the channels to stay nearest,
  // or null), then puts the feet on the floor when asked.
  void channels_from(const std::vector<Eigen::Vector3d>& positions, const double* previous, double* channels) const;
  // Moves the root (position channels) along up so the lowest foot point is on the floor.
  void put_on_floor(double* channels) const;
  double floor_height() const { return floor_; }
  const std::vector<char>& placed() const { return placed_; }
  const std::vector<Eigen::Vector3d>& reference_positions() const { return reference_; }

 private:
  void draw_channels_baseline(SampleRandom& random, double* channels) const;
  bool draw_vt_channels(SampleRandom& random, double* channels) const;
  // Draws every joint's angles (z, w) and places them on the reference posture (x), turned when asked.
  bool draw_placed(SampleRandom& random, std::vector<double>& z, std::vector<double>& w,
                   std::vector<Eigen::Vector3d>& x) const;

  SampleOptions options_;
  Skeleton skeleton_;
  HumanoidMapping mapping_;
  const RegionModel* model_ = nullptr;
  FeasibleRegions regions_;
  std::vector<ModelJoint> joints_;               // model joints on this skeleton
  std::vector<int> region_of_;                   // per joint: index into regions_.regions
  std::vector<RegionDensity> density_;           // per joint (drawn joints)
  std::vector<char> drawn_;                      // per joint
  std::vector<int> order_;                       // joints in placing order (indices into joints_)
  std::vector<int> seed_;                        // skeleton joints placed from the reference posture
  std::vector<double> length_;                   // per joint: |x(v) - x(r1)| at the reference posture
  std::vector<char> kept_;                       // per joint: angles from the kept posture
  std::vector<double> kept_zeta_, kept_omega_;   // per joint (calibrated)
  RestCalibration calibration_;
  std::vector<Eigen::Vector3d> reference_;       // reference posture positions
  std::vector<double> reference_channels_;       // channels of the reference posture (rest: zeros, or frame 0)
  std::vector<char> placed_;                     // per skeleton joint: a landmark the sampler places
  int rigid_right_arm_ = -1;                     // joints_ index of RightArm when carried with the chest
  std::array<int, 3> rigid_frame_{-1, -1, -1};   // its chest frame: LeftArm, Spine, its r1 (skeleton joints)
  Eigen::Vector3d rigid_local_ = Eigen::Vector3d::Zero();  // its offset from r1 in that frame (reference posture)
  std::vector<int> anchor_;                      // per skeleton joint: itself, or for a zero-length joint its parent's anchor
  PoseFitPlan plan_;
  CapsuleBody capsules_;
  std::vector<int> foot_points_;  // skeleton joints at and below the ankles
  Eigen::Vector3d up_ = Eigen::Vector3d::UnitY();
  double floor_ = 0, body_height_ = 1;
  ChannelBox box_;
};

}  // namespace vtmotion
