// The conditioned reference table (the default) against the paper's Table I, the one rule for undefined
// torsion, honest partial whole-body figures, and sampled postures that keep the pelvis rigid and pass
// check on their own rig.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "test_data.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/region_penalty.hpp"
#include "vtmotion/sampling.hpp"
#include "vtmotion/vector_torsion.hpp"

using namespace vtmotion;
namespace fs = std::filesystem;
using Vec3 = Eigen::Vector3d;
using vtmotion::testing_data::data_file;
using vtmotion::testing_data::synthetic_file;

namespace {
constexpr double kDeg = 180.0 / M_PI;

MotionFile cmu_walk() { return read_bvh(data_file("cmu-mb/02_01.bvh")); }

// Frame angle of each table's joints over a motion: the median of asin(frame sine), degrees.
std::vector<double> median_frame_angles(const MotionFile& m, ReferenceTable table) {
  const HumanoidMapping map = map_humanoid(m.skeleton);
  const auto refs = canonical_reference_joints(m.skeleton, map, table);
  const auto x = world_positions(m.skeleton, m.motion, FrameRange{1, -1, 4});
  const std::size_t n = static_cast<std::size_t>(m.skeleton.joint_count()), frames = x.size() / n;
  std::vector<double> out;
  for (const auto& r : refs) {
    std::vector<double> a;
    for (std::size_t f = 0; f < frames; ++f)
      a.push_back(frame_angle_deg(x[f * n + r.refs[2]], x[f * n + r.refs[1]], x[f * n + r.refs[0]]));
    std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
    out.push_back(a[a.size() / 2]);
  }
  return out;
}
}  // namespace

// Table I's Hips-Spine-Spine1 frame (Neck, Arms, UpLegs) is a few degrees from collinear on a real walk;
// every frame of the conditioned table is at least 15 degrees from it.
TEST(ReferenceTable, ConditionedFramesAreFarFromCollinear) {
  const MotionFile m = cmu_walk();
  const auto conditioned = median_frame_angles(m, ReferenceTable::conditioned);
  const auto paper = median_frame_angles(m, ReferenceTable::paper);
  ASSERT_EQ(conditioned.size(), 18u);
  ASSERT_EQ(paper.size(), 18u);
  const auto& order = paper_joint_order();
  for (std::size_t k = 0; k < 18; ++k) {
    if (order[k].find("Hand") == std::string::npos) {  // the hands keep Table I (a forearm along its clavicle)
      EXPECT_GT(conditioned[k], 15.0) << order[k];
    }
    EXPECT_GE(conditioned[k], paper[k] - 1e-9) << order[k];
  }
  for (const char* j : {"Neck", "LeftArm", "RightArm", "LeftUpLeg", "RightUpLeg"}) {
    const auto k = static_cast<std::size_t>(std::find(order.begin(), order.end(), j) - order.begin());
    EXPECT_LT(paper[k], 10.0) << j;
  }
}

// r1 and r2 are Table I's landmarks (at one point on the CMU rig where an alternative names the rig's own
// joint): zeta is the paper's on every joint and frame.
TEST(ReferenceTable, ZetaIsThePapersOnTheCmuRig) {
  const MotionFile m = cmu_walk();
  const HumanoidMapping map = map_humanoid(m.skeleton);
  const MotionAngles c = motion_angles(m.skeleton, m.motion, canonical_reference_joints(m.skeleton, map, ReferenceTable::conditioned));
  const MotionAngles p = motion_angles(m.skeleton, m.motion, canonical_reference_joints(m.skeleton, map, ReferenceTable::paper));
  ASSERT_EQ(c.refs.size(), p.refs.size());
  for (int f = 0; f < c.frames; f += 7)
    for (int k = 0; k < static_cast<int>(c.refs.size()); ++k) EXPECT_NEAR(c.zeta(f, k), p.zeta(f, k), 1e-9) << k;
  // ... and omega is not: the azimuth reference moved.
  double moved = 0;
  for (int k = 0; k < static_cast<int>(c.refs.size()); ++k) moved = std::max(moved, std::abs(c.omega(10, k) - p.omega(10, k)));
  EXPECT_GT(moved, 10.0);
}

TEST(ReferenceTable, AlternativesResolveToTheRigsOwnJoint) {
  const MotionFile cc = read_bvh(synthetic_file("ccbase_02_01.bvh"));
  const HumanoidMapping map = map_humanoid(cc.skeleton);
  ASSERT_TRUE(resolve_reference(map, "LowerBack|Hips"));
  EXPECT_EQ(cc.skeleton.joint(*resolve_reference(map, "LowerBack|Hips")).name, "CC_Base_Waist");
  EXPECT_EQ(cc.skeleton.joint(*resolve_reference(map, "Hips")).name, "CC_Base_Hip");
  EXPECT_FALSE(resolve_reference(map, "NoSuch|AlsoNot"));
  EXPECT_EQ(parse_reference_table("paper"), ReferenceTable::paper);
  EXPECT_EQ(parse_reference_table("conditioned"), ReferenceTable::conditioned);
  EXPECT_FALSE(parse_reference_table("canonical"));
}

// One rule: omega is undefined below kUndefinedFrameDeg between b1 and b2, defined above.
TEST(UndefinedTorsion, OneThresholdForAngles) {
  const Vec3 r2(0, 0, 0), r1(0, 0, 1), v(1, 0, 1.5);
  ReferenceJoints r;
  r.joint = 3;
  r.refs = {2, 1, 0};
  for (double deg : {kUndefinedFrameDeg - 0.1, kUndefinedFrameDeg + 0.1}) {
    // r3 below r2, off the axis by `deg`: b1 = r2 - r3 makes `deg` with b2 = r1 - r2.
    const Vec3 r3(-std::sin(deg / kDeg), 0, -std::cos(deg / kDeg));
    const Vec3 x[4] = {r3, r2, r1, v};
    double zeta = 0, omega = 0;
    frame_angles({r}, x, &zeta, &omega);
    EXPECT_NEAR(frame_angle_deg(r3, r2, r1), deg, 1e-9);
    EXPECT_NEAR(zeta, 180.0 - std::atan2(1.0, 0.5) * kDeg, 1e-9);
    EXPECT_EQ(std::isnan(omega), deg < kUndefinedFrameDeg) << deg;
    EXPECT_EQ(frame_defined(r3, r2, r1), deg >= kUndefinedFrameDeg);
  }
  // The penalty's fade follows the same rule: full weight from kUndefinedFrameDeg, none at half of it.
  const RegionPenaltyOptions po;
  EXPECT_EQ(po.fade_end_deg, kUndefinedFrameDeg);
  EXPECT_EQ(po.fade_begin_deg, 0.5 * kUndefinedFrameDeg);
}

// check judges an undefined omega on zeta alone: inside when some cell of zeta's row is, else the distance
// along the meridian to the nearest such row.
TEST(UndefinedTorsion, CheckJudgesZetaAlone) {
  RegionModel model(2.0);
  JointHistogram& h = model.get_or_add("LeftLeg", {"LeftUpLeg", "Hips", "RightUpLeg"}, false);
  for (int i = 0; i < 1000; ++i) model.add(h, 91.0, 181.0);  // one cell, zeta row [90, 92)
  FeasibleRegionOptions fo;
  fo.smoothing_deg = 0;
  fo.tolerance = false;
  const FeasibleRegion region(h, model, fo);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(region.contains(91.0, nan));
  EXPECT_EQ(region.distance_outside_deg(91.0, nan), 0.0);
  EXPECT_FALSE(region.contains(100.0, nan));
  EXPECT_NEAR(region.distance_outside_deg(100.0, nan), 8.0, 1e-9);  // to the row's upper edge at 92
  EXPECT_TRUE(std::isnan(region.distance_outside_deg(nan, nan)));
  EXPECT_FALSE(region.contains(91.0, 10.0));  // a defined omega is judged as usual
}

// A rig without a joint named Head: the whole-body share is marked partial, the reason given.
TEST(CheckPartial, MissingHeadMakesTheWholeBodyPartial) {
  MotionFile m = cmu_walk();
  const std::string text = write_bvh(m.skeleton, m.motion);
  std::string renamed = text;
  const std::size_t at = renamed.find("JOINT Head");
  ASSERT_NE(at, std::string::npos);
  renamed.replace(at, 10, "JOINT Skull");
  const MotionFile headless = parse_bvh(renamed, "headless.bvh");
  const RegionModel& model = read_default_model();
  const CheckResult full = check_motion(m, model);
  EXPECT_FALSE(full.partial());
  EXPECT_EQ(full.paper_joints_checked, 18);
  CheckOptions o;
  o.humanoid_test = false;
  const CheckResult r = check_motion(headless, model, o);
  EXPECT_TRUE(r.partial());
  EXPECT_EQ(r.paper_joints_checked, 17);
  EXPECT_EQ(r.paper_joints_in_model, 18);
  ASSERT_EQ(r.not_checked.size(), 1u);
  EXPECT_EQ(r.not_checked[0], "Head");
  EXPECT_EQ(r.not_checked_reasons[0], "no joint maps to Head");
}

namespace {
double distance(const std::vector<Vec3>& x, const HumanoidMapping& map, const char* a, const char* b) {
  return (x[*map.joint_of(a)] - x[*map.joint_of(b)]).norm();
}
}  // namespace

// The pelvis is one rigid body: no sampled posture changes its width (the sampler places the pelvis from the
// reference posture as one piece), and every sampled posture is inside by check on its own rig, read back
// from the written file with a calibration.
TEST(SampledPostures, PelvisRigidAndInsideOnEveryRig) {
  const RegionModel& model = read_default_model();
  for (const fs::path& file : {data_file("cmu-mb/02_01.bvh"), synthetic_file("ccbase_02_01.bvh"), synthetic_file("mixamo_02_01.bvh"),
                               synthetic_file("bandai_02_01.bvh")}) {
    const MotionFile m = read_bvh(file);
    SampleOptions so;
    so.seed = 3;
    const PostureSampler s(m, &model, so);
    SampleCounts counts;
    const Motion out = s.sample_postures(60, counts, 2);
    ASSERT_EQ(out.frame_count, 60) << file.filename();
    const MotionFile back = parse_bvh(write_bvh(s.skeleton(), out), "sampled.bvh");
    const HumanoidMapping map = map_humanoid(back.skeleton);
    const std::vector<Vec3> rest = world_positions(m.skeleton, m.motion, FrameRange{0, 1, 1});
    const double width = distance(rest, map, "LeftUpLeg", "RightUpLeg");
    const double shoulders = distance(rest, map, "LeftArm", "RightArm");
    const auto x = world_positions(back.skeleton, back.motion);
    const std::size_t n = static_cast<std::size_t>(back.skeleton.joint_count());
    for (int f = 0; f < out.frame_count; ++f) {
      const std::vector<Vec3> pose(x.begin() + static_cast<std::ptrdiff_t>(f * n), x.begin() + static_cast<std::ptrdiff_t>((f + 1) * n));
      EXPECT_NEAR(distance(pose, map, "LeftUpLeg", "RightUpLeg") / width, 1.0, 0.03) << file.filename() << " frame " << f;
      // The chest too: the right shoulder is carried with the left (measured 0.94-1.03 over these rigs: the
      // fit to Euler channels reaches the carried place only approximately where a rig turns its chest elsewhere).
      EXPECT_NEAR(distance(pose, map, "LeftArm", "RightArm") / shoulders, 1.0, 0.07) << file.filename() << " frame " << f;
    }
    // A rig whose rest pose is not a posture (Bandai Namco's bones along X) gives a sampled file with no
    // standing frame to calibrate from: check cannot judge it in the model's frames (a known gap,
    // docs/notes/reference-table.md); the sampler itself judges it through its reference posture.
    if (file.filename() == "bandai_02_01.bvh") continue;
    CheckOptions co;
    co.humanoid_test = false;
    const CheckResult r = check_motion(back, model, co);
    EXPECT_EQ(r.frames_outside, 0) << file.filename();
    EXPECT_EQ(r.calibration.rfind("none", 0), std::string::npos) << file.filename() << ": " << r.calibration;
    EXPECT_FALSE(r.partial()) << file.filename();
  }
}
