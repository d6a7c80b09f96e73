#pragma once
// Random motions through the feasible regions (DOMAIN.md section 5): key postures drawn near the previous
// one (each joint's next (zeta, omega) from its density times a Gaussian around the current direction), each
// joint's bone direction moved from key to key along the great circle in its reference frame with an eased
// (smoothstep) timing, the segment's duration set so no joint goes faster than its learned speeds allow;
// every frame is checked (regions, capsules) and a key whose path leaves a region is redrawn. The lowest foot
// point stays on the floor and does not slide while it carries the body.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "vtmotion/learn.hpp"
#include "vtmotion/sampling.hpp"

namespace vtmotion {

// Per joint, percentiles of the frame-to-frame angular speed of its bone direction in its reference frame
// (calibrated as the model's angles), degrees per second, learned from motion capture.
struct JointSpeed {
  double p50 = 0, p90 = 0, p99 = 0, p999 = 0;
  std::uint64_t samples = 0;
};
struct JointSpeeds {
  std::map<std::string, JointSpeed> joints;  // model (canonical) names
  std::uint64_t frames = 0, files = 0;
  std::vector<std::string> inputs;
};
// From motions (the angle pass learning uses: canonical references, rest calibration), leaving out the added
// T-pose frame 0 of cgspeed files. Files that fail are skipped; throws Error when none could be read.
JointSpeeds learn_joint_speeds(const std::vector<MotionInput>& inputs, const RegionModel& model);
// JSON sidecar beside a model ({"format": "vtmotion-speeds", "version": 1, "joints": {NAME: {p50, p90, p99,
// p999, samples}}, ...}): the model file's format stays as it is. Throws ParseError on bad files.
std::string joint_speeds_to_json(const JointSpeeds& speeds);
JointSpeeds joint_speeds_from_json(const std::string& text, const std::string& file_name);
JointSpeeds read_joint_speeds(const std::filesystem::path& path);
// The shipped speeds (constraints/default-speeds.json, beside the default model). Throws Error when absent.
JointSpeeds read_default_joint_speeds();

struct MotionSampleOptions {
  int frames = 300;
  double fps = 30.0;
  double key_sigma_deg = 20.0;   // spread of a joint's next key around its current direction
  double speed_share = 0.9;      // segment speeds from this percentile (p90) ...
  double speed_margin = 1.6;     // ... and never above p99.9 / margin (smoothstep peaks at 1.5x the mean)
  int key_attempts = 60;         // draws of a key before the motion holds still for a while
  bool anchor_feet = true;       // the supporting foot point does not slide
};

struct MotionSampleReport {
  SampleCounts counts;       // attempts of the first posture
  int keys = 0;              // key postures reached
  int keys_redrawn = 0;      // keys whose path left a region or intersected
  int holds = 0;             // times no key was found and the motion held still
  int frames_failing = 0;    // output frames that fail the checks (0 unless holds started from a failing posture)
  // Measured on the output: the largest frame-to-frame joint speed over that joint's p99.9 (<= 1 is the
  // target), and the joint.
  double max_speed_ratio = 0;
  std::string max_speed_joint;
};

// A motion of options.frames frames at options.fps for the sampler's skeleton (method vt). Deterministic for
// options.seed.
Motion sample_motion(const PostureSampler& sampler, const JointSpeeds& speeds, const MotionSampleOptions& options,
                     std::uint64_t seed, MotionSampleReport& report,
                     const std::function<void(int, int)>& progress = {});

// Per frame pair, the largest ratio of a joint's angular speed to its p99.9 (joints without speeds skipped).
double max_speed_ratio(const PostureSampler& sampler, const JointSpeeds& speeds, const Motion& motion,
                       std::string* joint = nullptr);

}  // namespace vtmotion
