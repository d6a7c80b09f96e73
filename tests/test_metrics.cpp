// Retargeting metrics (DOMAIN.md section 6) on hand-made motions with known answers: a foot that slides at
// a known speed, a known heading turn, a known floor offset, a known jerk, contact runs and gaps, bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <sstream>
#include <string>

#include "vtmotion/bvh.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/metrics.hpp"

using namespace vtmotion;

namespace {

// A small humanoid with the cgspeed MotionBuilder names. Rest: standing, arms out (a T-pose), Y up.
// H = ankle -> hips (40 + 40 + 10) + hips -> head (10 + 20 + 15 + 10) = 145; L = 40 + 40 = 80.
// Root channels: Xposition Yposition Zposition Yrotation Xrotation Zrotation (so Yrotation turns the whole
// body about the vertical); every other joint Zrotation Xrotation Yrotation.
constexpr double kH = 145.0, kL = 80.0;
constexpr int kChannels = 6 + 3 * 20;
const char* kHierarchy = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation
  JOINT LeftUpLeg
  {
    OFFSET 10 0 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT LeftLeg
    {
      OFFSET 0 -40 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT LeftFoot
      {
        OFFSET 0 -40 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT LeftToeBase
        {
          OFFSET 0 -4 10
          CHANNELS 3 Zrotation Xrotation Yrotation
          End Site
          {
            OFFSET 0 -1 5
          }
        }
      }
    }
  }
  JOINT RightUpLeg
  {
    OFFSET -10 0 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT RightLeg
    {
      OFFSET 0 -40 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT RightFoot
      {
        OFFSET 0 -40 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT RightToeBase
        {
          OFFSET 0 -4 10
          CHANNELS 3 Zrotation Xrotation Yrotation
          End Site
          {
            OFFSET 0 -1 5
          }
        }
      }
    }
  }
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Spine1
    {
      OFFSET 0 20 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT Neck
      {
        OFFSET 0 15 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT Head
        {
          OFFSET 0 10 0
          CHANNELS 3 Zrotation Xrotation Yrotation
          End Site
          {
            OFFSET 0 15 0
          }
        }
      }
      JOINT LeftShoulder
      {
        OFFSET 5 12 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT LeftArm
        {
          OFFSET 10 0 0
          CHANNELS 3 Zrotation Xrotation Yrotation
          JOINT LeftForeArm
          {
            OFFSET 25 0 0
            CHANNELS 3 Zrotation Xrotation Yrotation
            JOINT LeftHand
            {
              OFFSET 25 0 0
              CHANNELS 3 Zrotation Xrotation Yrotation
              End Site
              {
                OFFSET 10 0 0
              }
            }
          }
        }
      }
      JOINT RightShoulder
      {
        OFFSET -5 12 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT RightArm
        {
          OFFSET -10 0 0
          CHANNELS 3 Zrotation Xrotation Yrotation
          JOINT RightForeArm
          {
            OFFSET -25 0 0
            CHANNELS 3 Zrotation Xrotation Yrotation
            JOINT RightHand
            {
              OFFSET -25 0 0
              CHANNELS 3 Zrotation Xrotation Yrotation
              End Site
              {
                OFFSET -10 0 0
              }
            }
          }
        }
      }
    }
  }
}
)";

// Channel indices (joint order as in kHierarchy).
enum J { Hips, LUpLeg, LLeg, LFoot, LToe, RUpLeg, RLeg, RFoot, RToe, Spine, Spine1, Neck, Head, LShoulder, LArm, LForeArm, LHand,
         RShoulder, RArm, RForeArm, RHand };
int rot(int joint, int k) { return 6 + 3 * (joint - 1) + k; }  // k: 0 Z, 1 X, 2 Y

// The standing pose: arms down (so frame 0 is not a T-pose), toe end sites on y = 0.
std::vector<double> standing() {
  std::vector<double> v(kChannels, 0.0);
  v[1] = 85.0;  // 40 + 40 + 4 + 1 below the hips
  v[rot(LArm, 0)] = -80.0;
  v[rot(RArm, 0)] = 80.0;
  return v;
}

MotionFile make_motion(int frames, double frame_time, const std::function<void(int, double, std::vector<double>&)>& pose,
                       const std::string& name = "synthetic.bvh", const std::string& hierarchy = kHierarchy) {
  std::ostringstream text;
  text.precision(17);
  text << hierarchy << "MOTION\nFrames: " << frames << "\nFrame Time: " << frame_time << "\n";
  for (int f = 0; f < frames; ++f) {
    std::vector<double> v = standing();
    pose(f, f * frame_time, v);
    for (int c = 0; c < kChannels; ++c) text << (c ? " " : "") << v[c];
    text << "\n";
  }
  return parse_bvh(text.str(), name);
}

MeasuredMotion measured(int frames, double dt, const std::function<void(int, double, std::vector<double>&)>& pose) {
  return measure_motion(make_motion(frames, dt, pose));
}

void still(int, double, std::vector<double>&) {}

}  // namespace

TEST(Metrics, UnitsAndUpAxisOfTheSyntheticRig) {
  const MeasuredMotion m = measured(20, 1.0 / 120, still);
  EXPECT_EQ(m.mapping.profile, "cmu-mb");
  EXPECT_DOUBLE_EQ(m.height, kH);
  EXPECT_DOUBLE_EQ(m.leg_length, kL);
  EXPECT_EQ(m.up_axis, "+Y");
  EXPECT_FALSE(m.tpose_dropped);
  EXPECT_EQ(m.first_frame, 0);
  EXPECT_NEAR(m.sole_height[0][3], 0.0, 1e-12);  // the toe end site
}

TEST(Metrics, PercentileInterpolatesLinearly) {
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2, 5}, 50), 3.0);
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4, 5}, 5), 1.2);  // position 0.2 between 1 and 2
  EXPECT_DOUBLE_EQ(percentile({1, 2}, 95), 1.95);
  EXPECT_TRUE(std::isnan(percentile({}, 50)));
}

TEST(Metrics, ContactRunsMergeGapsShorterThanFiftyMilliseconds) {
  const double dt = 1.0 / 120;
  // Runs [2, 4] and [10, 12]: a gap of 5 frames (41.7 ms) is merged.
  std::vector<char> f(20, 0);
  for (int i : {2, 3, 4, 10, 11, 12}) f[i] = 1;
  auto runs = contact_runs(f, dt);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0], std::make_pair(2, 12));
  // A gap of 6 frames (50 ms) is not.
  f.assign(20, 0);
  for (int i : {2, 3, 4, 11, 12}) f[i] = 1;
  runs = contact_runs(f, dt);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0], std::make_pair(2, 4));
  EXPECT_EQ(runs[1], std::make_pair(11, 12));
  // At 60 fps 2 missing frames (33 ms) merge, 3 (50 ms) do not.
  f.assign(12, 0);
  for (int i : {0, 1, 4, 5, 9}) f[i] = 1;
  runs = contact_runs(f, 1.0 / 60);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0], std::make_pair(0, 5));
  EXPECT_EQ(runs[1], std::make_pair(9, 9));
}

TEST(Metrics, StandingStillIsInContactEverywhere) {
  const MeasuredMotion m = measured(60, 1.0 / 120, still);
  const Contacts c = detect_contacts(m);
  ASSERT_EQ(c.joints.size(), 4u);  // both ankles and toes
  for (const auto& j : c.joints) EXPECT_DOUBLE_EQ(j.share, 1.0) << j.joint;
  EXPECT_DOUBLE_EQ(c.foot_share[0], 1.0);
  EXPECT_NEAR(c.ankle_floor, 5.0, 1e-12);  // ankles 5 above the toe tips
  EXPECT_NEAR(c.toe_floor, 1.0, 1e-12);
  EXPECT_NEAR(c.sole_floor, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.height_threshold, 0.05 * kH);
  EXPECT_DOUBLE_EQ(c.speed_threshold, 0.2 * kH);
}

TEST(Metrics, ContactsFollowTheHeightAndSpeedThresholds) {
  // The body rises by 0.1 H (above the 0.05 H threshold) during frames 40..79, then from frame 100 to 140
  // slides along x at 0.3 H/s (above the 0.2 H/s threshold) and stays there.
  const double dt = 1.0 / 120;
  const MeasuredMotion m = measured(200, dt, [&](int f, double, std::vector<double>& v) {
    if (f >= 40 && f < 80) v[1] += 0.1 * kH;
    v[0] += 0.3 * kH * dt * std::clamp(f - 100, 0, 40);
  });
  const Contacts c = detect_contacts(m);
  ASSERT_EQ(c.joints.size(), 4u);
  for (const auto& j : c.joints) {
    // Out of contact: 40..79 up, and 39 and 80 whose central differences see the jump; 101..139 sliding
    // (100 and 140 see half the speed, 0.15 H/s, and stay in contact).
    int contacts = 0;
    for (int f = 0; f < 200; ++f) contacts += j.contact[f];
    EXPECT_EQ(contacts, 200 - 42 - 39) << j.joint;
    for (int f : {20, 38, 81, 99, 100, 140, 170}) EXPECT_EQ(j.contact[f], 1) << j.joint << " frame " << f;
    for (int f : {39, 60, 80, 101, 120, 139}) EXPECT_EQ(j.contact[f], 0) << j.joint << " frame " << f;
  }
  EXPECT_NEAR(c.foot_share[0], 119.0 / 200, 1e-15);
}

TEST(Metrics, SlidingFootGivesItsDriftAndSpeed) {
  // The source stands still (in contact on all four foot joints for the whole clip); the output is the same
  // body sliding along z at 0.1 H/s for 1 s: plant drift 0.1 H / L, sliding 0.1 H/s on every step.
  const double dt = 1.0 / 120, v = 0.1 * kH;
  const int frames = 121;
  const MeasuredMotion s = measured(frames, dt, still);
  const MeasuredMotion o = measured(frames, dt, [&](int, double t, std::vector<double>& c) { c[2] += v * t; });
  ScoreOptions opt;
  opt.time_offset = 0.0;
  const ScoreResult r = score_motion(s, o, opt);
  EXPECT_EQ(r.output_plant.runs, 4);
  EXPECT_NEAR(r.output_plant.drift_mean, v * 1.0 / kL, 1e-12);
  EXPECT_NEAR(r.output_plant.drift_max, v * 1.0 / kL, 1e-12);
  EXPECT_NEAR(r.output_plant.sliding_mean, 0.1, 1e-9);
  EXPECT_NEAR(r.output_plant.sliding_p95, 0.1, 1e-9);
  EXPECT_EQ(r.output_plant.contact_steps, 4 * (frames - 1));
  EXPECT_NEAR(r.source_plant.drift_mean, 0.0, 1e-15);
  EXPECT_NEAR(r.source_plant.sliding_mean, 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(r.contact_share[0], 1.0);
  EXPECT_DOUBLE_EQ(r.contact_share[1], 1.0);
  // Same body, same directions: fidelity 0; a rigid shift leaves the floor where it was.
  for (const auto& p : r.pose) EXPECT_NEAR(p.mean_deg, 0.0, 1e-6) << p.group;
  EXPECT_NEAR(r.floor_offset, 0.0, 1e-12);
  EXPECT_NEAR(r.penetration_max, 0.0, 1e-12);
  EXPECT_NEAR(r.bone_length_error, 0.0, 1e-15);
}

TEST(Metrics, HandFidelityIsTheHandToItsEndSite) {
  // The rig's hands end in End Sites (no fingers): the output's left hand turned 30 degrees about the
  // forearm's perpendicular, the right one not: hand group 30 and 0 degrees, mean 15; nothing else moves.
  const double dt = 1.0 / 120;
  const MeasuredMotion s = measured(40, dt, still);
  const MeasuredMotion o = measured(40, dt, [](int, double, std::vector<double>& c) { c[rot(LHand, 0)] = 30.0; });
  ASSERT_EQ(o.hand_end[0].size(), 40u);
  ScoreOptions opt;
  opt.time_offset = 0.0;
  const ScoreResult r = score_motion(s, o, opt);
  bool seen = false;
  for (const auto& p : r.pose) {
    if (p.group != "hand") {
      EXPECT_NEAR(p.mean_deg, 0.0, 1e-9) << p.group;
      continue;
    }
    seen = true;
    EXPECT_EQ(p.samples, 80);
    EXPECT_NEAR(p.mean_deg, 15.0, 1e-9);
    EXPECT_NEAR(p.p95_deg, 30.0, 1e-9);
  }
  EXPECT_TRUE(seen);
}

TEST(Metrics, DriftIsTheLargestDistanceFromTheRunsFirstFrame) {
  // The output's feet go 0.02 L out along x and come back within the contact: drift 0.02 L, not 0.
  const double dt = 1.0 / 120;
  const MeasuredMotion s = measured(100, dt, still);
  const MeasuredMotion o = measured(100, dt, [&](int f, double, std::vector<double>& c) {
    c[0] += 0.02 * kL * std::sin(M_PI * f / 99.0);
  });
  ScoreOptions opt;
  opt.time_offset = 0.0;
  const ScoreResult r = score_motion(s, o, opt);
  EXPECT_NEAR(r.output_plant.drift_mean, 0.02 * std::sin(M_PI * 49 / 99.0), 1e-12);
}

namespace {

// The output is the source (a walk-like swing of the legs and arms, moving along z) turned by `turn`
// degrees about the vertical and moved elsewhere.
void swing(int, double t, std::vector<double>& c) {
  c[2] += 60.0 * t;
  c[rot(LUpLeg, 1)] = 25.0 * std::sin(2 * M_PI * t);
  c[rot(RUpLeg, 1)] = -25.0 * std::sin(2 * M_PI * t);
  c[rot(LLeg, 1)] = 20.0 + 20.0 * std::sin(2 * M_PI * t);
  c[rot(LArm, 1)] = 30.0 * std::sin(2 * M_PI * t);
}
MeasuredMotion turned(const std::function<void(int, double, std::vector<double>&)>& pose, double turn, int frames = 90) {
  return measured(frames, 1.0 / 60, [&](int f, double t, std::vector<double>& c) {
    pose(f, t, c);
    const double a = turn * M_PI / 180, x = c[0], z = c[2];
    c[0] = std::cos(a) * x + std::sin(a) * z + 300.0;  // Ry(a) applied to the root position
    c[2] = -std::sin(a) * x + std::cos(a) * z - 50.0;
    c[3] += turn;  // Yrotation first: the whole body turns
  });
}

}  // namespace

TEST(Metrics, KnownHeadingTurnIsUndoneExactlyWhenAsked) {
  const MeasuredMotion s = measured(90, 1.0 / 60, swing), o = turned(swing, 120.0);
  ScoreOptions opt;
  opt.time_offset = 0.0;
  opt.heading = HeadingAlignment::exact;
  const ScoreResult r = score_motion(s, o, opt);
  EXPECT_NEAR(r.heading_deg, -120.0, 1e-9);  // turning the output back onto the source
  EXPECT_NEAR(r.heading_error_deg, 0.0, 1e-9);
  for (const auto& p : r.pose) EXPECT_NEAR(p.mean_deg, 0.0, 1e-5) << p.group;
  EXPECT_NEAR(r.hands_error_max, 0.0, 1e-9);
  EXPECT_NEAR(r.head_error_max, 0.0, 1e-9);
  EXPECT_NEAR(r.jerk_ratio, 1.0, 1e-9);
}

// By default the heading is aligned by quarter turns (DOMAIN 6): a rig facing another way by convention
// (90 or 180 degrees) scores as the unturned copy; any other turn of the whole motion shows, as the residual
// heading error and in the pose figures.
TEST(Metrics, HeadingIsAlignedByQuarterTurnsAndTheRestShows) {
  const MeasuredMotion s = measured(90, 1.0 / 60, swing);
  ScoreOptions opt;
  opt.time_offset = 0.0;
  for (const double turn : {90.0, 180.0, -90.0}) {
    const ScoreResult r = score_motion(s, turned(swing, turn), opt);
    EXPECT_NEAR(std::remainder(r.heading_deg + turn, 360.0), 0.0, 1e-9) << turn;
    EXPECT_NEAR(r.heading_error_deg, 0.0, 1e-9) << turn;
    for (const auto& p : r.pose) EXPECT_NEAR(p.mean_deg, 0.0, 1e-5) << turn << " " << p.group;
  }
  const ScoreResult r120 = score_motion(s, turned(swing, 120.0), opt);
  EXPECT_NEAR(r120.heading_deg, -90.0, 1e-9);
  EXPECT_NEAR(r120.heading_error_deg, 30.0, 1e-9);
  // Standing still, turned by 10 degrees: the toe bone (0, -4, 10) turns by the angle between it and
  // Ry(10 deg) of it, in every frame; before, exact alignment hid the turn (0 degrees).
  const MeasuredMotion still_s = measured(40, 1.0 / 60, still);
  const ScoreResult r10 = score_motion(still_s, turned(still, 10.0, 40), opt);
  EXPECT_NEAR(r10.heading_deg, 0.0, 1e-12);
  EXPECT_NEAR(r10.heading_error_deg, 10.0, 1e-9);
  const Eigen::Vector3d toe(0, -4, 10);
  const double a = 10.0 * M_PI / 180;
  const Eigen::Vector3d toe_turned(toe.x() * std::cos(a) + toe.z() * std::sin(a), toe.y(), -toe.x() * std::sin(a) + toe.z() * std::cos(a));
  const double expected = std::atan2(toe.cross(toe_turned).norm(), toe.dot(toe_turned)) * 180 / M_PI;
  EXPECT_NEAR(r10.pose[2].mean_deg, expected, 1e-6) << r10.pose[2].group;
  ASSERT_EQ(r10.pose[2].group, "foot");
}

TEST(Metrics, FloorOffsetAndPenetrationOfALoweredBody) {
  // Output 0.01 H lower than the source, standing: floor offset -0.01 H, every frame 0.01 H deep.
  const double dt = 1.0 / 120;
  const MeasuredMotion s = measured(40, dt, still);
  const MeasuredMotion o = measured(40, dt, [&](int, double, std::vector<double>& c) { c[1] -= 0.01 * kH; });
  ScoreOptions opt;
  opt.time_offset = 0.0;
  const ScoreResult r = score_motion(s, o, opt);
  EXPECT_NEAR(r.floor_offset, -0.01, 1e-12);
  EXPECT_NEAR(r.floor_offset_sole, -0.01, 1e-12);
  EXPECT_NEAR(r.penetration_mean, 0.01, 1e-12);
  EXPECT_NEAR(r.penetration_max, 0.01, 1e-12);
  // Raised instead: hovering, nothing below.
  const MeasuredMotion up = measured(40, dt, [&](int, double, std::vector<double>& c) { c[1] += 0.03 * kH; });
  const ScoreResult h = score_motion(s, up, opt);
  EXPECT_NEAR(h.floor_offset, 0.03, 1e-12);
  EXPECT_NEAR(h.penetration_max, 0.0, 1e-15);
}

TEST(Metrics, JerkRatioOfCubicPaths) {
  // Root x = a t^3 / 6 (jerk a) in the source and b t^3 / 6 in the output: the ratio is b / a exactly
  // (third differences of a cubic are exact), and the jerk itself a / H.
  const double dt = 1.0 / 100, a = 30.0, b = 75.0;
  const MeasuredMotion s = measured(50, dt, [&](int, double t, std::vector<double>& c) { c[0] += a * t * t * t / 6; });
  const MeasuredMotion o = measured(50, dt, [&](int, double t, std::vector<double>& c) { c[0] += b * t * t * t / 6; });
  ScoreOptions opt;
  opt.time_offset = 0.0;
  const ScoreResult r = score_motion(s, o, opt);
  EXPECT_NEAR(r.jerk_source, a / kH, 1e-6 * a / kH);
  EXPECT_NEAR(r.jerk_output, b / kH, 1e-6 * b / kH);
  EXPECT_NEAR(r.jerk_ratio, b / a, 1e-6);
}

TEST(Metrics, BoneLengthErrorAgainstATarget) {
  // A target whose LeftLeg offset is 2 units longer: the output (our rig) misses it by 2 / H.
  const double dt = 1.0 / 120;
  const MeasuredMotion s = measured(20, dt, still);
  std::string h = kHierarchy;
  const std::string from = "JOINT LeftLeg\n    {\n      OFFSET 0 -40 0";
  const auto at = h.find(from);
  ASSERT_NE(at, std::string::npos);
  h.replace(at, from.size(), "JOINT LeftLeg\n    {\n      OFFSET 0 -42 0");
  std::string text = h + "MOTION\nFrames: 0\nFrame Time: 0.01\n";
  const MotionFile target = parse_bvh(text, "target.bvh");
  ScoreOptions opt;
  opt.time_offset = 0.0;
  opt.target = &target.skeleton;
  const ScoreResult r = score_motion(s, s, opt);
  EXPECT_NEAR(r.bone_length_error, 2.0 / kH, 1e-12);
  EXPECT_EQ(r.bone_length_worst_joint, "LeftLeg");
}

TEST(Metrics, AnAddedTPoseFrameIsLeftOut) {
  // Frame 0: the rest pose (arms out, a T-pose) far from frame 1; then a walk-like swing.
  const double dt = 1.0 / 120;
  const MeasuredMotion m = measured(100, dt, [](int f, double t, std::vector<double>& c) {
    if (f == 0) {
      c[rot(LArm, 0)] = c[rot(RArm, 0)] = 0;
      return;
    }
    c[rot(LUpLeg, 1)] = 20.0 * std::sin(2 * M_PI * t);
  });
  EXPECT_TRUE(m.tpose_dropped) << m.tpose_reason;
  EXPECT_EQ(m.first_frame, 1);
  EXPECT_EQ(m.motion_frames(), 99);
  // Arms down in frame 0 (a posture): kept.
  const MeasuredMotion k = measured(100, dt, [](int, double t, std::vector<double>& c) { c[rot(LUpLeg, 1)] = 20.0 * std::sin(2 * M_PI * t); });
  EXPECT_FALSE(k.tpose_dropped) << k.tpose_reason;
  // A T-pose that is the motion itself (no jump): kept.
  const MeasuredMotion t = measured(100, dt, [](int, double, std::vector<double>& c) { c[rot(LArm, 0)] = c[rot(RArm, 0)] = 0; });
  EXPECT_FALSE(t.tpose_dropped) << t.tpose_reason;
}

TEST(Metrics, TheTimeOffsetSearchFindsAShift) {
  // The output starts 9 source frames (75 ms) late: output frame k is source frame k + 9.
  const double dt = 1.0 / 120;
  auto swing = [](double t, std::vector<double>& c) {
    c[rot(LUpLeg, 1)] = 25.0 * std::sin(2 * M_PI * 0.8 * t);
    c[rot(RUpLeg, 1)] = -25.0 * std::sin(2 * M_PI * 0.8 * t + 0.3);
    c[rot(LArm, 1)] = 30.0 * std::sin(2 * M_PI * 1.1 * t);
  };
  const MeasuredMotion s = measured(200, dt, [&](int, double t, std::vector<double>& c) { swing(t, c); });
  const MeasuredMotion o = measured(150, dt, [&](int, double t, std::vector<double>& c) { swing(t + 9 * dt, c); });
  const ScoreResult r = score_motion(s, o, {});
  EXPECT_TRUE(r.time_offset_searched);
  EXPECT_NEAR(r.time_offset, 9 * dt, 1e-12);
  for (const auto& p : r.pose) EXPECT_NEAR(p.mean_deg, 0.0, 1e-6) << p.group;
}

TEST(Metrics, BadInputsGiveClearErrors) {
  // Not a humanoid: a chain of three joints.
  const MotionFile chain = parse_bvh(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " JOINT b\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\n"
      "MOTION\nFrames: 5\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n"
      "0 0 0 0 0 0 0 0 0\n",
      "chain.bvh");
  try {
    measure_motion(chain);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("chain.bvh: not a humanoid"), std::string::npos) << w;
    EXPECT_NE(w.find("Hips"), std::string::npos) << w;
    EXPECT_NE(w.find("LeftFoot"), std::string::npos) << w;
  }
  // NaN in the channels (the reader refuses NaN text, so the values are set directly): LeftLeg's rotation
  // moves LeftFoot, the first joint whose position is not finite.
  MotionFile bad = make_motion(10, 0.01, still, "nan.bvh");
  bad.motion.frame(4)[rot(LLeg, 1)] = std::nan("");
  try {
    measure_motion(bad);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("nan.bvh: frame 4, joint LeftFoot: the position is not finite"), std::string::npos) << w;
  }
  // Too short, and no overlap in time.
  EXPECT_THROW(measure_motion(make_motion(3, 0.01, still)), Error);
  const MeasuredMotion s = measured(20, 0.01, still);
  ScoreOptions late;
  late.time_offset = 10.0;
  try {
    score_motion(s, s, late);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fall within the source's time"), std::string::npos) << e.what();
  }
  // A target without the output's joints.
  const MotionFile other = parse_bvh(
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 0\nFrame Time: 0.01\n",
      "other.bvh");
  ScoreOptions t;
  t.time_offset = 0.0;
  t.target = &other.skeleton;
  try {
    score_motion(s, s, t);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("joints the target skeleton does not have: LeftUpLeg"), std::string::npos) << e.what();
  }
}

namespace {
// The synthetic rig with arms of 60 + 60 (longer than the legs' 80: not a humanoid's proportions).
std::string long_armed_hierarchy() {
  std::string h = kHierarchy;
  for (const char* from : {"OFFSET 25 0 0", "OFFSET -25 0 0"})
    for (std::size_t at; (at = h.find(from)) != std::string::npos;)
      h.replace(at, std::strlen(from), from[7] == '-' ? "OFFSET -60 0 0" : "OFFSET 60 0 0");
  return h;
}
}  // namespace

TEST(Metrics, ScoresThatMayMisleadAreWarned) {
  const MeasuredMotion s = measured(120, 1.0 / 60, swing);
  ScoreOptions searched;
  // The same motion at the same times: no warning.
  EXPECT_TRUE(score_motion(s, measured(120, 1.0 / 60, swing), searched).warnings.empty());
  // The output starts 0.5 s into the source: the best offset searched lies at the window's edge.
  const MeasuredMotion late = measured(60, 1.0 / 60, [](int f, double t, std::vector<double>& c) { swing(f, t + 0.5, c); });
  const ScoreResult edge = score_motion(s, late, searched);
  EXPECT_NEAR(std::abs(edge.time_offset), 0.25, 1e-9);
  ASSERT_EQ(edge.warnings.size(), 1u);
  EXPECT_NE(edge.warnings[0].find("edge of the window searched"), std::string::npos) << edge.warnings[0];
  ScoreOptions given;
  given.time_offset = 0.5;
  const ScoreResult right = score_motion(s, late, given);
  EXPECT_TRUE(right.warnings.empty()) << right.warnings.front();
  EXPECT_NEAR(right.pose[0].mean_deg, 0.0, 1e-6);
  // Another motion: thighs 60 degrees forward and arms raised by 60 degrees: limbs 60 degrees off.
  const MeasuredMotion other = measured(120, 1.0 / 60, [](int f, double t, std::vector<double>& c) {
    swing(f, t, c);
    c[rot(LUpLeg, 1)] = c[rot(RUpLeg, 1)] = -60.0;
    c[rot(LLeg, 1)] = 0;
    c[rot(LArm, 1)] = 0;
    c[rot(LArm, 0)] = -20.0;
    c[rot(RArm, 0)] = 20.0;
  });
  given.time_offset = 0.0;
  const ScoreResult diff = score_motion(s, other, given);
  ASSERT_EQ(diff.warnings.size(), 1u);
  EXPECT_NE(diff.warnings[0].find("do not look like the same motion"), std::string::npos) << diff.warnings[0];
  // A rig the humanoid test refuses (arms longer than legs) is warned about, whichever side it is on.
  const MeasuredMotion beast = measure_motion(make_motion(120, 1.0 / 60, swing, "beast.bvh", long_armed_hierarchy()));
  const ScoreResult b = score_motion(s, beast, given);
  ASSERT_FALSE(b.warnings.empty());
  EXPECT_NE(b.warnings[0].find("output beast.bvh: not a humanoid"), std::string::npos) << b.warnings[0];
  EXPECT_NE(score_motion(beast, s, given).warnings.at(0).find("source beast.bvh: not a humanoid"), std::string::npos);
  EXPECT_NE(score_json(b).find("\"warnings\""), std::string::npos);
}
