// Rest-pose calibration: rigs that differ only in where they put the trunk's landmarks must give the
// same calibrated angles for the same posture, the canonical rig must be left alone, and rigs whose rest
// pose is not a posture must be recognised.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "test_data.hpp"
#include "vtmotion/asf_amc.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/region_penalty.hpp"
#include "vtmotion/rest_calibration.hpp"

using namespace vtmotion;

namespace {

std::filesystem::path shared_dir() { return VTMOTION_SHARED_DIR; }

struct RigOffsets {
  Eigen::Vector3d spine{0, 10, 0}, spine1{0, 12, 0}, left_hip{9, -6, 0}, right_hip{-9, -6, 0};
  Eigen::Vector3d thigh{0, -40, 0};
};

std::string v3(const Eigen::Vector3d& v) {
  std::ostringstream o;
  o.precision(17);
  o << v.x() << " " << v.y() << " " << v.z();
  return o.str();
}

// A humanoid with the canonical names; `frames` rows of channel values (rotations in degrees).
std::string humanoid_bvh(const RigOffsets& o, const std::vector<std::vector<double>>& frames) {
  const char* rot = "CHANNELS 3 Zrotation Xrotation Yrotation\n";
  auto leg = [&](const std::string& side, const Eigen::Vector3d& hip) {
    return "JOINT " + side + "UpLeg\n{\nOFFSET " + v3(hip) + "\n" + rot + "JOINT " + side + "Leg\n{\nOFFSET " + v3(o.thigh) +
           "\n" + rot + "JOINT " + side + "Foot\n{\nOFFSET 0 -40 0\n" + rot + "JOINT " + side +
           "ToeBase\n{\nOFFSET 0 -5 12\n" + rot + "End Site\n{\nOFFSET 0 0 5\n}\n}\n}\n}\n}\n";
  };
  auto arm = [&](const std::string& side, double s) {
    return "JOINT " + side + "Arm\n{\nOFFSET " + v3({15 * s, 6, 0}) + "\n" + rot + "JOINT " + side + "ForeArm\n{\nOFFSET " +
           v3({25 * s, 0, 0}) + "\n" + rot + "JOINT " + side + "Hand\n{\nOFFSET " + v3({22 * s, 0, 0}) + "\n" + rot +
           "End Site\n{\nOFFSET " + v3({8 * s, 0, 0}) + "\n}\n}\n}\n}\n";
  };
  std::string s = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  s += "JOINT Spine\n{\nOFFSET " + v3(o.spine) + "\n" + rot + "JOINT Spine1\n{\nOFFSET " + v3(o.spine1) + "\n" + rot;
  s += "JOINT Neck\n{\nOFFSET 0 8 0\n" + std::string(rot) + "JOINT Head\n{\nOFFSET 0 8 0\n" + rot + "End Site\n{\nOFFSET 0 8 0\n}\n}\n}\n";
  s += arm("Left", 1) + arm("Right", -1) + "}\n}\n";
  s += leg("Left", o.left_hip) + leg("Right", o.right_hip) + "}\n";
  s += "MOTION\nFrames: " + std::to_string(frames.size()) + "\nFrame Time: 0.01\n";
  for (const auto& f : frames) {
    std::ostringstream row;
    row.precision(17);
    for (double v : f) row << v << " ";
    s += row.str() + "\n";
  }
  return s;
}

std::vector<std::vector<double>> random_frames(int count, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-40.0, 40.0), move(-50.0, 50.0);
  std::vector<std::vector<double>> frames;
  for (int f = 0; f < count; ++f) {
    std::vector<double> row(static_cast<std::size_t>(channels));
    for (int c = 0; c < channels; ++c) row[c] = c < 3 ? move(rng) : angle(rng);
    frames.push_back(row);
  }
  return frames;
}

double angle_gap(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

MotionAngles calibrated_angles(const MotionFile& m, RestCalibration* out = nullptr) {
  const HumanoidMapping mapping = map_humanoid(m.skeleton);
  MotionAngles a = motion_angles(m.skeleton, m.motion, canonical_reference_joints(m.skeleton, mapping, ReferenceTable::paper));
  const RestCalibration c = rest_calibration(m.skeleton, mapping, a.refs, &m.motion);
  apply_rest_calibration(c, a);
  if (out) *out = c;
  return a;
}

int column_of(const MotionAngles& a, const Skeleton& sk, const std::string& joint) {
  for (std::size_t k = 0; k < a.refs.size(); ++k)
    if (sk.joint(a.refs[k].joint).name == joint) return static_cast<int>(k);
  return -1;
}

// Rig B of the tests below: the Spine landmark moved forward and down (Spine1 compensating, so everything
// above stays put) and the hip joints moved down.
RigOffsets moved_trunk_landmarks() {
  RigOffsets b;
  b.spine = {0, 8, 3};
  b.spine1 = {0, 14, -3};
  b.left_hip = {8, -8, 0};
  b.right_hip = {-8, -8, 0};
  return b;
}

}  // namespace

TEST(RestCalibration, MovedTrunkLandmarksGiveTheSameLegAngles) {
  // Rig B moves the Spine landmark (forward and down, Spine1 compensating so everything above stays
  // put) and the hip joints (down): the knees' frames (LeftUpLeg, Hips, Spine) turn by a constant
  // rotation inside the pelvis while the thighs stay the same bones, and the rest body frame is the same.
  const RigOffsets a_off, b_off = moved_trunk_landmarks();
  const int channels = 6 + 3 * 18;
  const auto frames = random_frames(40, channels, 7);
  const MotionFile a = parse_bvh(humanoid_bvh(a_off, frames), "a.bvh");
  const MotionFile b = parse_bvh(humanoid_bvh(b_off, frames), "b.bvh");
  ASSERT_EQ(a.skeleton.channel_count(), channels);
  RestCalibration ca, cb;
  const MotionAngles ga = calibrated_angles(a, &ca), gb = calibrated_angles(b, &cb);
  ASSERT_TRUE(ca.standing) << ca.reason;
  ASSERT_TRUE(cb.standing) << cb.reason;
  EXPECT_EQ(ca.source, "rest pose");
  const HumanoidMapping ma = map_humanoid(a.skeleton), mb = map_humanoid(b.skeleton);
  const MotionAngles raw_a = motion_angles(a.skeleton, a.motion, canonical_reference_joints(a.skeleton, ma, ReferenceTable::paper));
  const MotionAngles raw_b = motion_angles(b.skeleton, b.motion, canonical_reference_joints(b.skeleton, mb, ReferenceTable::paper));
  for (const char* joint : {"LeftLeg", "RightLeg"}) {
    const int k = column_of(ga, a.skeleton, joint);
    ASSERT_GE(k, 0) << joint;
    ASSERT_EQ(k, column_of(gb, b.skeleton, joint));
    EXPECT_TRUE(ca.calibrated[k]) << joint;
    EXPECT_TRUE(cb.calibrated[k]) << joint;
    double raw_gap = 0;
    for (int f = 0; f < ga.frames; ++f) {
      EXPECT_NEAR(ga.zeta(f, k), gb.zeta(f, k), 1e-9) << joint << " frame " << f;
      EXPECT_LT(angle_gap(ga.omega(f, k), gb.omega(f, k)), 1e-9) << joint << " frame " << f;
      raw_gap = std::max({raw_gap, std::abs(raw_a.zeta(f, k) - raw_b.zeta(f, k)), angle_gap(raw_a.omega(f, k), raw_b.omega(f, k))});
    }
    EXPECT_GT(raw_gap, 5.0) << joint << ": the rigs' raw angles should differ, or the test proves nothing";
  }
  // The hip joint seen from the spine axis is a rig constant: after the shift both rigs agree.
  for (const char* joint : {"LeftUpLeg", "RightUpLeg"}) {
    const int k = column_of(ga, a.skeleton, joint);
    ASSERT_GE(k, 0) << joint;
    for (int f = 0; f < ga.frames; ++f) {
      EXPECT_NEAR(ga.zeta(f, k), gb.zeta(f, k), 1e-9) << joint << " frame " << f;
      EXPECT_GT(std::abs(raw_a.zeta(f, k) - raw_b.zeta(f, k)), 5.0) << joint;
    }
  }
}

TEST(RestCalibration, LimbFramesAreLeftAloneAndNearCollinearSpineFramesShiftZetaOnly) {
  const MotionFile a = parse_bvh(humanoid_bvh(RigOffsets{}, random_frames(3, 6 + 3 * 18, 3)), "a.bvh");
  RestCalibration c;
  const MotionAngles g = calibrated_angles(a, &c);
  const HumanoidMapping mapping = map_humanoid(a.skeleton);
  const MotionAngles raw = motion_angles(a.skeleton, a.motion, canonical_reference_joints(a.skeleton, mapping, ReferenceTable::paper));
  for (const char* joint : {"LeftHand", "RightHand", "LeftFoot", "RightFoot", "LeftToeBase", "RightToeBase"}) {
    const int k = column_of(g, a.skeleton, joint);
    ASSERT_GE(k, 0) << joint;
    EXPECT_FALSE(c.calibrated[k]) << joint;
    EXPECT_FALSE(c.shifted[k]) << joint;
    for (int f = 0; f < g.frames; ++f) {
      EXPECT_EQ(g.zeta(f, k), raw.zeta(f, k)) << joint;
      EXPECT_EQ(g.omega(f, k), raw.omega(f, k)) << joint;
    }
  }
  // This rig's spine is straight at rest: Table I's frames of these joints are collinear there.
  // Canonical rest zeta, by hand from the table in rest_calibration.cpp: LeftUpLeg is the angle at Hips
  // between Spine (0.01961, 2.05450, -0.14112) and LeftUpLeg (1.65674, -1.80282, 0.62477); on this rig
  // between (0, 10, 0) and (9, -6, 0): atan2(9, -6).
  const Eigen::Vector3d spine(0.01961, 2.05450, -0.14112), hip(1.65674, -1.80282, 0.62477);
  const double canonical = std::acos(spine.dot(hip) / (spine.norm() * hip.norm())) * 180.0 / M_PI;
  const double rig = std::atan2(9.0, -6.0) * 180.0 / M_PI;
  const int up = column_of(g, a.skeleton, "LeftUpLeg");
  ASSERT_GE(up, 0);
  EXPECT_NEAR(c.zeta_shift_deg[up], canonical - rig, 1e-9);
  for (const char* joint : {"LeftUpLeg", "RightUpLeg", "Neck", "Head", "LeftArm", "RightArm"}) {
    const int k = column_of(g, a.skeleton, joint);
    ASSERT_GE(k, 0) << joint;
    EXPECT_FALSE(c.calibrated[k]) << joint;
    EXPECT_TRUE(c.shifted[k]) << joint;
    EXPECT_NE(c.zeta_shift_deg[k], 0.0) << joint;
    for (int f = 0; f < g.frames; ++f) {
      EXPECT_NEAR(g.zeta(f, k), std::clamp(raw.zeta(f, k) + c.zeta_shift_deg[k], 0.0, 180.0), 1e-12) << joint;
      EXPECT_EQ(g.omega(f, k), raw.omega(f, k)) << joint;
    }
  }
}

TEST(RestCalibration, CanonicalRigIsTheIdentity) {
  const auto file = testing_data::data_file("cmu-mb/02_01.bvh");  // or examples/02_01.bvh, identical
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "shared data not found: " << file;
  const MotionFile m = read_bvh(file);
  const HumanoidMapping mapping = map_humanoid(m.skeleton);
  const std::vector<ReferenceJoints> refs = canonical_reference_joints(m.skeleton, mapping, ReferenceTable::paper);
  const RestCalibration c = rest_calibration(m.skeleton, mapping, refs, &m.motion);
  ASSERT_TRUE(c.standing) << c.reason;
  EXPECT_EQ(c.source, "rest pose");
  std::vector<std::string> calibrated;
  for (std::size_t k = 0; k < refs.size(); ++k) {
    if (!c.calibrated[k]) continue;
    calibrated.push_back(mapping.canonical_of_joint[refs[k].joint]);
    const double angle = Eigen::AngleAxisd(c.canonical_from_rig[k]).angle() * 180.0 / M_PI;
    EXPECT_LT(angle, 1e-3) << calibrated.back();  // the table holds the rest positions to 5 decimals
  }
  EXPECT_EQ(calibrated, (std::vector<std::string>{"Spine1", "Spine", "LeftForeArm", "RightForeArm", "LeftLeg", "RightLeg"}));
  for (std::size_t k = 0; k < refs.size(); ++k) EXPECT_LT(std::abs(c.zeta_shift_deg[k]), 1e-3);
  EXPECT_EQ(c.calibrated_count(), 12);  // and UpLegs, Arms, Neck, Head shifted by (about) 0
}

TEST(RestCalibration, RestPoseThatIsNotAPostureFallsBackToFrameZero) {
  // Every bone along +X at rest (as Bandai Namco's rig): not standing; frame 0 may be.
  RigOffsets o;
  o.spine = {10, 0, 0};
  o.spine1 = {12, 0, 0};
  o.left_hip = {6, 0, 0};
  o.right_hip = {6, 0, 0.5};
  o.thigh = {40, 0, 0};
  std::vector<std::vector<double>> still(2, std::vector<double>(6 + 3 * 18, 0.0));
  const MotionFile m = parse_bvh(humanoid_bvh(o, still), "x.bvh");
  const HumanoidMapping mapping = map_humanoid(m.skeleton);
  const RestBodyFrame body = rest_body_frame(m.skeleton.rest_positions(), mapping);
  EXPECT_FALSE(body.standing);
  EXPECT_FALSE(body.reason.empty());
  const auto refs = canonical_reference_joints(m.skeleton, mapping, ReferenceTable::paper);
  const RestCalibration c = rest_calibration(m.skeleton, mapping, refs, &m.motion);
  EXPECT_FALSE(c.standing);  // frame 0 is the rest pose here
  EXPECT_NE(c.reason.find("; nor does frame 0"), std::string::npos) << c.reason;
  EXPECT_EQ(c.calibrated_count(), 0);

  // A Bandai Namco file, or without ../shared the synthetic rig of the same style (every OFFSET along X,
  // the real translations in position channels: no posture at rest; tests/data/synthetic).
  auto bandai = shared_dir() / "data/bandai-namco/dataset-1_bow_proud_001.bvh";
  if (!std::filesystem::exists(bandai)) bandai = testing_data::synthetic_file("bandai_02_01.bvh");
  const MotionFile b = read_bvh(bandai);
  const HumanoidMapping bm = map_humanoid(b.skeleton);
  const RestCalibration cb = rest_calibration(b.skeleton, bm, canonical_reference_joints(b.skeleton, bm, ReferenceTable::paper), &b.motion);
  EXPECT_TRUE(cb.standing) << cb.reason;
  EXPECT_EQ(cb.source, "frame 0");
  EXPECT_FALSE(cb.reason.empty());
  EXPECT_GE(cb.calibrated_count(), 6);
}

TEST(RestCalibration, ModelFileKeepsTheCalibrationAndRejectsUnknownOnes) {
  const auto dir = std::filesystem::temp_directory_path() / "vtmotion_rest_calibration";
  std::filesystem::create_directories(dir);
  RegionModel m(10.0);
  m.calibration = std::string(kRestCalibrationName);
  m.get_or_add("LeftLeg", {"LeftUpLeg", "Hips", "Spine"}, true).counts[3] = 5;
  write_region_model(m, dir / "m.json");
  EXPECT_EQ(read_region_model(dir / "m.json").calibration, kRestCalibrationName);
  RegionModel raw(10.0);
  write_region_model(raw, dir / "raw.json");
  EXPECT_EQ(read_region_model(dir / "raw.json").calibration, "");
  {
    std::string text = region_model_to_json(m);
    const auto at = text.find(std::string(kRestCalibrationName));
    ASSERT_NE(at, std::string::npos);
    text.replace(at, kRestCalibrationName.size(), "future-2");
    try {
      region_model_from_json(text, "future.json");
      ADD_FAILURE() << "accepted an unknown calibration";
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("unknown calibration 'future-2'"), std::string::npos) << e.what();
      EXPECT_GT(e.where().line, 1);
    }
  }
  RegionModel other(10.0);
  other.get_or_add("LeftLeg", {"LeftUpLeg", "Hips", "Spine"}, true).counts[3] = 1;
  other.provenance.frames = 1;
  EXPECT_THROW(m.merge(other), Error);  // raw and calibrated angles do not add up
  RegionModel empty(10.0);
  empty.merge(m);
  EXPECT_EQ(empty.calibration, kRestCalibrationName);
  // A model made in code with a calibration this version does not know: learning into it fails and,
  // as for any failing motion, adds nothing.
  RegionModel bogus(10.0);
  bogus.calibration = "future-2";
  const MotionFile walk = parse_bvh(humanoid_bvh(RigOffsets{}, random_frames(2, 6 + 3 * 18, 5)), "walk.bvh");
  EXPECT_THROW(add_motion_to_model(bogus, walk, map_humanoid(walk.skeleton)), Error);
  EXPECT_TRUE(bogus.joints.empty());
  std::filesystem::remove_all(dir);
}

TEST(RestCalibration, CheckThroughCanonicalNamesOnOtherRigs) {
  // The same CMU trial on the Daz rig, and a Mixamo dance, against regions learned from CMU subject 02:
  // with calibration the knees are inside as on the CMU rig; without, the Daz knees are outside always.
  const auto mb = shared_dir() / "data/cmu-mb";
  const auto daz = shared_dir() / "data/cmu-daz/02_03.bvh";
  if (!std::filesystem::exists(daz) || !std::filesystem::exists(mb)) GTEST_SKIP() << "shared data not found: " << daz;
  std::vector<MotionInput> train;
  for (const char* f : {"02_01.bvh", "02_02.bvh", "02_03.bvh", "02_04.bvh", "02_05.bvh", "02_06.bvh", "02_07.bvh"})
    train.push_back({mb / f, ""});
  LearnOptions lo;
  lo.threads = 2;
  const RegionModel calibrated = learn_regions(train, lo).model;
  lo.rest_calibration = false;
  const RegionModel raw = learn_regions(train, lo).model;
  EXPECT_EQ(calibrated.calibration, kRestBoneCalibrationName);  // the conditioned table's default
  EXPECT_EQ(raw.calibration, "");
  const MotionFile d = read_bvh(daz);
  const CheckResult with = check_motion(d, calibrated), without = check_motion(d, raw);
  EXPECT_NE(with.calibration.find("rest pose, 12 of 16"), std::string::npos) << with.calibration;
  auto share = [](const CheckResult& r, const std::string& joint) {
    for (const auto& j : r.joints)
      if (j.joint == joint) return j.outside_share;
    return -1.0;
  };
  // Measured: knees 100% outside without, 8% and 10% with (7 training files); elbows 90% and 69%
  // without, 0% with.
  for (const char* joint : {"LeftLeg", "RightLeg"}) {
    EXPECT_GT(share(without, joint), 0.9) << joint;
    EXPECT_LT(share(with, joint), 0.15) << joint;
  }
  for (const char* joint : {"LeftForeArm", "RightForeArm"}) {
    EXPECT_GT(share(without, joint), 0.5) << joint;
    EXPECT_LT(share(with, joint), 0.05) << joint;
  }
  // On the CMU rig itself the calibration is nearly the identity: the same frames are outside.
  const MotionFile cmu = read_bvh(mb / "02_03.bvh");
  const CheckResult cal_cmu = check_motion(cmu, calibrated), raw_cmu = check_motion(cmu, raw);
  ASSERT_EQ(cal_cmu.joints.size(), raw_cmu.joints.size());
  for (std::size_t k = 0; k < cal_cmu.joints.size(); ++k)
    EXPECT_NEAR(cal_cmu.joints[k].outside_share, raw_cmu.joints[k].outside_share, 0.01) << cal_cmu.joints[k].joint;
}

TEST(RestCalibration, AsfAndMotionBuilderConversionsOfOneTrialAgree) {
  // The MotionBuilder BVH drops the ASF's thorax, so the raw upper-body angles of the same capture
  // differ by about 25 degrees; calibrated, the mean zeta of every joint on both files should agree.
  const auto mb = testing_data::data_file("cmu-mb/02_01.bvh");  // identical copies in examples/ and tests/data
  const auto asf = testing_data::data_file("cmu-asfamc/02.asf");
  if (!std::filesystem::exists(mb) || !std::filesystem::exists(asf)) GTEST_SKIP() << "shared data not found: " << mb;
  const MotionFile a = read_bvh(mb);
  const MotionFile b = read_asf_amc(asf, testing_data::data_file("cmu-asfamc/02_01.amc"));
  auto means = [](const MotionFile& m, bool calibrate, int first_frame) {
    const HumanoidMapping mapping = map_humanoid(m.skeleton);
    MotionAngles g = motion_angles(m.skeleton, m.motion, canonical_reference_joints(m.skeleton, mapping, ReferenceTable::paper));
    if (calibrate) apply_rest_calibration(rest_calibration(m.skeleton, mapping, g.refs, &m.motion), g);
    std::map<std::string, double> mean;
    for (std::size_t k = 0; k < g.refs.size(); ++k) {
      double sum = 0;
      int n = 0;
      for (int f = first_frame; f < g.frames; ++f)
        if (std::isfinite(g.zeta(f, static_cast<int>(k)))) sum += g.zeta(f, static_cast<int>(k)), ++n;
      mean[mapping.canonical_of_joint[g.refs[k].joint]] = sum / n;
    }
    return mean;
  };
  // BVH frame 0 is a T-pose; AMC frame k is BVH frame k + 1.
  const auto raw_a = means(a, false, 1), raw_b = means(b, false, 0), cal_a = means(a, true, 1), cal_b = means(b, true, 0);
  EXPECT_GT(std::abs(raw_a.at("LeftArm") - raw_b.at("LeftArm")), 20.0);
  EXPECT_GT(std::abs(raw_a.at("LeftForeArm") - raw_b.at("LeftForeArm")), 20.0);
  for (const char* joint : {"LeftArm", "RightArm", "LeftForeArm", "RightForeArm", "LeftLeg", "RightLeg", "LeftUpLeg", "Spine"})
    EXPECT_NEAR(cal_a.at(joint), cal_b.at(joint), 1.0) << joint << " raw " << raw_a.at(joint) << " vs " << raw_b.at(joint);
}

TEST(RestCalibration, PenaltyOnBothRigsAgrees) {
  // The solver's penalty with calibrated_penalty_options sees the same posture on rigs A and B (the
  // moved-landmark pair above) as the same, for the knees (rotated frames). The UpLegs' shift fixes
  // zeta only, so their penalties need not agree.
  const RigOffsets a_off, b_off = moved_trunk_landmarks();
  const auto frames = random_frames(30, 6 + 3 * 18, 11);
  const MotionFile a = parse_bvh(humanoid_bvh(a_off, frames), "a.bvh");
  const MotionFile b = parse_bvh(humanoid_bvh(b_off, frames), "b.bvh");
  // A region: a cap of 40 degrees around the direction (zeta 90, omega 90).
  const int zb = 90, wb = 180;
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(zb) * wb, 0);
  for (int z = 0; z < zb; ++z)
    for (int w = 0; w < wb; ++w)
      mask[static_cast<std::size_t>(z) * wb + w] = angular_distance_deg(2.0 * z + 1.0, 2.0 * w + 1.0, 90.0, 90.0) < 40.0;
  const RegionDistanceField field(mask, zb, wb, 2.0);
  const HumanoidMapping ma = map_humanoid(a.skeleton), mb = map_humanoid(b.skeleton);
  const auto refs = canonical_reference_joints(a.skeleton, ma, ReferenceTable::paper);
  ASSERT_EQ(refs.size(), canonical_reference_joints(b.skeleton, mb, ReferenceTable::paper).size());
  const RestCalibration ca = rest_calibration(a.skeleton, ma, refs, &a.motion);
  const RestCalibration cb = rest_calibration(b.skeleton, mb, canonical_reference_joints(b.skeleton, mb, ReferenceTable::paper), &b.motion);
  const auto pa = world_positions(a.skeleton, a.motion), pb = world_positions(b.skeleton, b.motion);
  const int n = a.skeleton.joint_count();
  int nonzero = 0;
  for (const char* joint : {"LeftLeg", "RightLeg"}) {
    std::size_t k = 0;
    while (k < refs.size() && a.skeleton.joint(refs[k].joint).name != joint) ++k;
    ASSERT_LT(k, refs.size());
    const RegionPenaltyOptions oa = calibrated_penalty_options(ca, k), ob = calibrated_penalty_options(cb, k);
    const auto& r = refs[k];
    for (int f = 0; f < a.motion.frame_count; ++f) {
      auto at = [&](const std::vector<Eigen::Vector3d>& p, int j) { return p[static_cast<std::size_t>(f) * n + j]; };
      const double ra = region_penalty_residual(field, oa, at(pa, r.refs[2]), at(pa, r.refs[1]), at(pa, r.refs[0]), at(pa, r.joint));
      const double rb = region_penalty_residual(field, ob, at(pb, r.refs[2]), at(pb, r.refs[1]), at(pb, r.refs[0]), at(pb, r.joint));
      EXPECT_NEAR(ra, rb, 1e-6) << joint << " frame " << f;
      nonzero += ra > 1.0;
    }
  }
  EXPECT_GT(nonzero, 5);  // some postures are outside the cap, so the comparison has teeth
}
