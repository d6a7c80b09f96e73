// Random postures from the feasible regions (sampling.hpp) and Euler channels from positions
// (pose_from_positions.hpp).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <set>

#include "test_data.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/pose_from_positions.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/sampling.hpp"

namespace vtmotion {
namespace {

using Vec3 = Eigen::Vector3d;
namespace td = testing_data;

MotionFile cmu_walk() { return read_bvh(td::data_file("cmu-mb/02_01.bvh")); }

std::vector<Vec3> fk(const Skeleton& sk, const double* channels) {
  KinematicsWorkspace<double> ws;
  forward_kinematics(sk, channels, ws);
  return ws.world_position;
}

TEST(SampleRandom, KnownValuesAndUniformRange) {
  // splitmix64 from state 0: the reference implementation's first outputs.
  std::uint64_t st = 0;
  EXPECT_EQ(splitmix64(st), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(splitmix64(st), 0x6e789e6aa1b965f4ULL);
  SampleRandom a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    differs = differs || x != c.uniform();
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 1.0);
  }
  EXPECT_TRUE(differs);
  // The mean of many uniforms is near 1/2 (sd of the mean 0.0029 for 10,000 draws).
  SampleRandom d(7);
  double sum = 0;
  for (int i = 0; i < 10000; ++i) sum += d.uniform();
  EXPECT_NEAR(sum / 10000, 0.5, 0.015);
}

TEST(PoseFromPositions, BestRotationRecoversAKnownRotation) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const std::vector<Vec3> from{{1, 0, 0}, {0, 1, 0}, {0.3, -0.2, 1}};
  std::vector<Vec3> to;
  for (const auto& v : from) to.push_back(r * v * 2.5);
  EXPECT_LT((best_rotation(from, to) - r).norm(), 1e-12);
  // One pair: the smallest rotation (about a x b).
  const Eigen::Matrix3d one = best_rotation({Vec3(1, 0, 0)}, {Vec3(0, 1, 0)});
  EXPECT_LT((one * Vec3(1, 0, 0) - Vec3(0, 1, 0)).norm(), 1e-15);
  EXPECT_LT((one * Vec3(0, 0, 1) - Vec3(0, 0, 1)).norm(), 1e-15);
}

// Every frame of a real CMU walk: positions -> channels -> positions gives every joint back to 1e-9 of the
// body's size (every bone of this rig has its own rotating joint), and the Euler triples reproduce the
// rotations they were extracted from.
TEST(PoseFromPositions, RoundTripOfARealWalkTo1e9) {
  const MotionFile m = cmu_walk();
  const Skeleton& sk = m.skeleton;
  std::vector<char> placed(static_cast<std::size_t>(sk.joint_count()), 0);
  // Placed: every joint that is not zero-length (zero-length ones share their parent's position).
  const auto zero = zero_length_joints(sk);
  for (int j = 0; j < sk.joint_count(); ++j) placed[j] = !zero[j];
  const PoseFitPlan plan = pose_fit_plan(sk, placed);
  std::vector<double> channels(static_cast<std::size_t>(sk.channel_count()));
  double worst = 0;
  for (int f = 1; f < m.motion.frame_count; f += 7) {
    const auto x = fk(sk, m.motion.frame(f).data());
    channels_from_positions(sk, plan, x.data(), m.motion.frame(f).data(), channels.data());
    const auto y = fk(sk, channels.data());
    for (int j = 0; j < sk.joint_count(); ++j) worst = std::max(worst, (x[j] - y[j]).norm());
  }
  EXPECT_LT(worst / sk.rest_height(), 1e-9) << worst;
}

TEST(Capsules, SegmentDistanceHandMade) {
  // Crossing segments 1 apart (x axis at z=0, y axis at z=1).
  EXPECT_NEAR(segment_distance(Vec3(-1, 0, 0), Vec3(1, 0, 0), Vec3(0, -1, 1), Vec3(0, 1, 1)), 1.0, 1e-15);
  // Parallel, overlapping: 2 apart.
  EXPECT_NEAR(segment_distance(Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(1, 2, 0), Vec3(3, 2, 0)), 2.0, 1e-15);
  // Collinear, disjoint: end to end 1.
  EXPECT_NEAR(segment_distance(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(5, 0, 0)), 1.0, 1e-15);
  // A point and a segment: 3-4-5.
  EXPECT_NEAR(segment_distance(Vec3(3, 4, 0), Vec3(3, 4, 0), Vec3(0, 0, 0), Vec3(0, -5, 0)), 5.0, 1e-15);
}

// Hand-made postures on the CMU skeleton: the rest pose does not intersect; the left hand moved into the
// middle of the trunk does (LeftHand/trunk or LeftForeArm/trunk); the left foot moved onto the right shin does.
TEST(Capsules, HandMadeIntersectingAndNonIntersectingPostures) {
  const MotionFile m = cmu_walk();
  const Skeleton& sk = m.skeleton;
  const HumanoidMapping map = map_humanoid(sk);
  const CapsuleBody body(sk, map);
  std::vector<Vec3> x = sk.rest_positions();
  EXPECT_FALSE(body.intersection(x.data())) << *body.intersection(x.data());
  // The standing frame 1 of the walk does not intersect either.
  const auto walk = fk(sk, m.motion.frame(1).data());
  EXPECT_FALSE(body.intersection(walk.data()));
  const int hips = *map.joint_of("Hips"), spine1 = *map.joint_of("Spine1");
  const int lfore = *map.joint_of("LeftForeArm"), lhand = *map.joint_of("LeftHand");
  std::vector<Vec3> y = x;
  const Vec3 belly = 0.5 * (x[hips] + x[spine1]);
  const Vec3 move = belly - y[lhand];
  // Move the forearm and everything below it rigidly so the wrist is at the belly.
  for (int j = lfore; j < sk.joint_count(); ++j) {
    int a = j;
    while (a >= 0 && a != lfore) a = sk.parent(a);
    if (a == lfore) y[j] += move;
  }
  const auto hit = body.intersection(y.data());
  ASSERT_TRUE(hit);
  EXPECT_TRUE(*hit == "LeftForeArm/trunk" || *hit == "LeftHand/trunk") << *hit;
  // The left shin over the right shin.
  std::vector<Vec3> z = x;
  const int lleg = *map.joint_of("LeftLeg"), rleg = *map.joint_of("RightLeg");
  const Vec3 shift = z[rleg] - z[lleg];
  for (int j = lleg; j < sk.joint_count(); ++j) {
    int a = j;
    while (a >= 0 && a != lleg) a = sk.parent(a);
    if (a == lleg) z[j] += shift;
  }
  const auto legs = body.intersection(z.data());
  ASSERT_TRUE(legs);
  EXPECT_NE(legs->find("Leg"), std::string::npos) << *legs;
}

TEST(PostureSampler, SameSeedSameFileOtherSeedOtherFile) {
  const MotionFile m = cmu_walk();
  const RegionModel model = read_default_model();
  SampleOptions o;
  o.seed = 5;
  const PostureSampler s(m, &model, o);
  SampleCounts c1, c2, c3;
  const Motion a = s.sample_postures(40, c1, 1);
  const Motion b = s.sample_postures(40, c2, 2);  // threads do not change the result
  EXPECT_EQ(write_bvh(s.skeleton(), a), write_bvh(s.skeleton(), b));
  EXPECT_EQ(c1.attempts, c2.attempts);
  SampleOptions o2 = o;
  o2.seed = 6;
  const PostureSampler s2(m, &model, o2);
  const Motion c = s2.sample_postures(40, c3, 1);
  EXPECT_NE(write_bvh(s.skeleton(), a), write_bvh(s.skeleton(), c));
}

// Every sampled posture is inside every region as `check` measures it (check_motion on the written BVH read
// back), with no self-intersection; joints drawn and verified both.
TEST(PostureSampler, EveryPostureInsideAsCheckMeasures) {
  const MotionFile m = cmu_walk();
  const RegionModel model = read_default_model();
  SampleOptions o;
  o.seed = 11;
  const PostureSampler s(m, &model, o);
  EXPECT_EQ(s.joints().size(), 18u);
  int drawn = 0;
  for (char d : s.drawn()) drawn += d;
  EXPECT_GE(drawn, 16);
  SampleCounts counts;
  const Motion out = s.sample_postures(200, counts, 2);
  EXPECT_EQ(counts.exhausted, 0);
  const MotionFile back = parse_bvh(write_bvh(s.skeleton(), out), "sampled.bvh");
  CheckOptions co;
  co.humanoid_test = false;
  const CheckResult r = check_motion(back, model, co);
  EXPECT_EQ(r.joints.size(), 18u);
  EXPECT_EQ(r.frames_outside, 0);
  for (const auto& jc : r.joints) EXPECT_EQ(jc.undefined_frames, 0) << jc.joint;
  for (int f = 0; f < back.motion.frame_count; ++f) {
    const auto x = fk(back.skeleton, back.motion.frame(f).data());
    EXPECT_FALSE(s.capsules().intersection(x.data())) << "frame " << f;
  }
}

// The drawn positions become channels exactly: the angles measured on the channels' forward kinematics are
// the angles measured on the drawn positions (to 1e-9 degrees) for every model joint.
TEST(PostureSampler, DrawnPositionsSurviveTheEulerConversion) {
  const MotionFile m = cmu_walk();
  const RegionModel model = read_default_model();
  SampleOptions o;
  o.feet_on_floor = false;
  const PostureSampler s(m, &model, o);
  const std::size_t nj = s.joints().size();
  std::vector<double> z1(nj), w1(nj), z2(nj), w2(nj), ch(static_cast<std::size_t>(s.skeleton().channel_count()));
  double worst = 0;
  for (int i = 0; i < 50; ++i) {
    SampleRandom r(3, static_cast<std::uint64_t>(i));
    std::vector<Vec3> x;
    ASSERT_TRUE(s.draw_positions(r, x));
    s.measure(x.data(), z1.data(), w1.data());
    s.channels_from(x, nullptr, ch.data());
    const auto y = fk(s.skeleton(), ch.data());
    s.measure(y.data(), z2.data(), w2.data());
    for (std::size_t k = 0; k < nj; ++k) {
      worst = std::max(worst, std::abs(z1[k] - z2[k]));
      double dw = std::abs(w1[k] - w2[k]);
      worst = std::max(worst, std::min(dw, 360 - dw));
    }
  }
  EXPECT_LT(worst, 1e-9);
}

// Baselines: uniform postures almost never land inside every region (validate measures 100% outside);
// box postures stay inside the training channels' ranges.
TEST(PostureSampler, BaselinesDrawWhatTheySay) {
  const MotionFile m = cmu_walk();
  const RegionModel model = read_default_model();
  SampleOptions o;
  o.method = SampleMethod::uniform;
  o.reject_outside = false;
  o.reject_self_intersection = false;
  const PostureSampler u(m, &model, o);
  SampleCounts cu;
  const Motion mu = u.sample_postures(100, cu, 1);
  int inside = 0;
  for (int f = 0; f < mu.frame_count; ++f) inside += u.judge(mu.frame(f).data()).outside.empty();
  EXPECT_LE(inside, 1);
  const ChannelBox box = channel_box_from_motions(m.skeleton, {&m});
  o.method = SampleMethod::box;
  o.box = &box;
  const PostureSampler b(m, &model, o);
  SampleCounts cb;
  const Motion mb = b.sample_postures(100, cb, 1);
  const auto lfore = *b.mapping().joint_of("LeftForeArm");
  const JointLayout& l = m.skeleton.layout(lfore);
  for (int f = 0; f < mb.frame_count; ++f)
    for (int k = 0; k < l.rotation_count; ++k) {
      const auto c = static_cast<std::size_t>(l.rotation_channel[k]);
      EXPECT_GE(mb.frame(f)[c], box.lo[c]);
      EXPECT_LE(mb.frame(f)[c], box.hi[c]);
    }
}

// --keep legs: the legs' angles are those of the given frame.
TEST(PostureSampler, KeptLegsKeepTheirAngles) {
  const MotionFile m = cmu_walk();
  const RegionModel model = read_default_model();
  SampleOptions o;
  o.keep = keep_group_joints("legs");
  o.keep_pose = &m;
  o.keep_frame = 100;
  const PostureSampler s(m, &model, o);
  SampleCounts c;
  const Motion out = s.sample_postures(5, c, 1);
  const std::size_t nj = s.joints().size();
  std::vector<double> z0(nj), w0(nj), z(nj), w(nj);
  const auto x0 = fk(m.skeleton, m.motion.frame(100).data());
  s.measure(x0.data(), z0.data(), w0.data());
  for (int f = 0; f < out.frame_count; ++f) {
    const auto x = fk(s.skeleton(), out.frame(f).data());
    s.measure(x.data(), z.data(), w.data());
    for (std::size_t k = 0; k < nj; ++k) {
      const std::string& n = s.joints()[k].name;
      if (!s.drawn()[k] || (n != "LeftLeg" && n != "LeftFoot" && n != "RightLeg" && n != "RightFoot")) continue;
      EXPECT_NEAR(z[k], z0[k], 1e-6) << n;
      EXPECT_NEAR(w[k], w0[k], 1e-6) << n;
    }
  }
  EXPECT_THROW(keep_group_joints("tail"), Error);
}

}  // namespace
}  // namespace vtmotion

namespace vtmotion {
namespace {

// Other rigs through their canonical names (the synthetic CC_Base and Bandai Namco rigs of the 02_01 walk):
// every posture passes the checks of the sampler (regions measured with the rig's calibration from its
// standing frame 0, capsules), and the written BVH keeps the rig's joints and channel layout.
TEST(PostureSampler, OtherRigsThroughCanonicalNames) {
  const RegionModel model = read_default_model();
  for (const char* name : {"ccbase_02_01.bvh", "bandai_02_01.bvh", "mixamo_02_01.bvh"}) {
    const MotionFile m = read_bvh(testing_data::synthetic_file(name));
    SampleOptions o;
    o.seed = 2;
    o.max_attempts = 5000;
    const PostureSampler s(m, &model, o);
    EXPECT_EQ(s.joints().size(), 18u) << name;
    SampleCounts c;
    const Motion out = s.sample_postures(30, c, 2);
    EXPECT_EQ(c.exhausted, 0) << name;
    const MotionFile back = parse_bvh(write_bvh(s.skeleton(), out), name);
    ASSERT_EQ(back.skeleton.joint_count(), m.skeleton.joint_count()) << name;
    // The writer may change the channel layout (Bandai Namco's constant position channels are dropped): judge
    // the positions of the file read back.
    for (int f = 0; f < back.motion.frame_count; ++f) {
      const auto x = fk(back.skeleton, back.motion.frame(f).data());
      EXPECT_TRUE(s.judge_positions(x.data()).ok()) << name << " " << f;
    }
  }
}

}  // namespace
}  // namespace vtmotion

#include "vtmotion/sample_motion.hpp"

namespace vtmotion {
namespace {

// A sampler that reaches no key posture would write a motion that stands still (Bandai Namco's rig did,
// exit 0, no channel ever changing): that is an error saying so. No attempt at a key is the same case.
TEST(SampleMotion, ASamplerThatReachesNoKeyIsAnError) {
  const MotionFile m = read_bvh(testing_data::data_file("cmu-mb/02_01.bvh"));
  const RegionModel model = read_default_model();
  const PostureSampler s(m, &model, {});
  MotionSampleOptions o;
  o.frames = 20;
  o.key_attempts = 0;
  MotionSampleReport r;
  try {
    sample_motion(s, read_default_joint_speeds(), o, 9, r);
    FAIL() << "a motion that never moves was returned";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("could not move this skeleton"), std::string::npos) << e.what();
  }
}

// A random motion: the same for a seed; every frame inside every region and free of self-intersection; no
// frame-to-frame joint speed above the shipped p99.9 (measured on the motion read back); no jump of the root.
TEST(SampleMotion, SmoothInsideAndDeterministic) {
  const MotionFile m = read_bvh(testing_data::data_file("cmu-mb/02_01.bvh"));
  const RegionModel model = read_default_model();
  const JointSpeeds speeds = read_default_joint_speeds();
  ASSERT_EQ(speeds.joints.size(), 18u);
  const PostureSampler s(m, &model, {});
  MotionSampleOptions o;
  o.frames = 150;
  o.fps = 30;
  MotionSampleReport r1, r2;
  const Motion a = sample_motion(s, speeds, o, 9, r1);
  const Motion b = sample_motion(s, speeds, o, 9, r2);
  EXPECT_EQ(write_bvh(s.skeleton(), a), write_bvh(s.skeleton(), b));
  ASSERT_EQ(a.frame_count, 150);
  EXPECT_DOUBLE_EQ(a.frame_time, 1.0 / 30);
  EXPECT_GE(r1.keys, 3);
  EXPECT_EQ(r1.frames_failing, 0);
  const MotionFile back = parse_bvh(write_bvh(s.skeleton(), a), "motion.bvh");
  for (int f = 0; f < back.motion.frame_count; ++f) EXPECT_TRUE(s.judge(back.motion.frame(f).data()).ok()) << f;
  std::string joint;
  const double ratio = max_speed_ratio(s, speeds, back.motion, &joint);
  EXPECT_GT(ratio, 0.0);
  EXPECT_LE(ratio, 1.0) << joint;
  // The hips move less than 0.1 H between frames (no jumps).
  const int hips = *s.mapping().joint_of("Hips");
  KinematicsWorkspace<double> ws;
  Eigen::Vector3d prev;
  for (int f = 0; f < back.motion.frame_count; ++f) {
    forward_kinematics(back.skeleton, back.motion.frame(f).data(), ws);
    if (f > 0) {
      EXPECT_LT((ws.world_position[hips] - prev).norm(), 0.1 * s.body_height()) << f;
    }
    prev = ws.world_position[hips];
  }
}

TEST(SampleMotion, SpeedsFileRoundTripAndErrors) {
  JointSpeeds s;
  s.frames = 10;
  s.files = 1;
  s.joints["Head"] = {1.5, 2.5, 3.5, 4.5, 7};
  const JointSpeeds t = joint_speeds_from_json(joint_speeds_to_json(s), "s.json");
  ASSERT_EQ(t.joints.size(), 1u);
  EXPECT_EQ(t.joints.at("Head").p999, 4.5);
  EXPECT_EQ(t.joints.at("Head").samples, 7u);
  EXPECT_THROW(joint_speeds_from_json("{", "s.json"), ParseError);
  EXPECT_THROW(joint_speeds_from_json(R"({"format":"vtmotion-speeds","version":2,"joints":{}})", "s.json"), ParseError);
  EXPECT_THROW(joint_speeds_from_json(R"({"format":"vtmotion-speeds","version":1,"joints":{"Head":{"p50":-1,"p90":1,"p99":1,"p999":1}}})", "s.json"),
               ParseError);
}

// Learned from the 02_01 walk alone: percentiles in order, and a walk's forearm (p50) is slower than its p99.9.
TEST(SampleMotion, LearnsSpeedPercentilesInOrder) {
  const RegionModel model = read_default_model();
  const JointSpeeds s = learn_joint_speeds({{testing_data::data_file("cmu-mb/02_01.bvh"), {}}}, model);
  EXPECT_EQ(s.files, 1u);
  EXPECT_EQ(s.frames, 343u);  // the added T-pose frame 0 left out
  ASSERT_TRUE(s.joints.count("LeftForeArm"));
  for (const auto& [name, v] : s.joints) {
    EXPECT_LE(v.p50, v.p90) << name;
    EXPECT_LE(v.p90, v.p99) << name;
    EXPECT_LE(v.p99, v.p999) << name;
    EXPECT_EQ(v.samples, 342u) << name;
  }
  EXPECT_GT(s.joints.at("LeftForeArm").p999, 2 * s.joints.at("LeftForeArm").p50);
}

}  // namespace
}  // namespace vtmotion

#include "vtmotion/sampling_eval.hpp"

namespace vtmotion {
namespace {

// Features are root- and heading-aligned: a posture turned about up and moved has the same features; the
// distance of two postures is the mean per-joint distance over H (hand-made: every joint 0.1 H apart).
TEST(SamplingEval, FeaturesIgnoreHeadingAndPosition) {
  const MotionFile m = read_bvh(testing_data::data_file("cmu-mb/02_01.bvh"));
  const HumanoidMapping map = map_humanoid(m.skeleton);
  const PostureFeatures feat(m.skeleton, map, Eigen::Vector3d::UnitY());
  EXPECT_EQ(feat.joint_count(), 19);
  KinematicsWorkspace<double> ws;
  forward_kinematics(m.skeleton, m.motion.frame(50).data(), ws);
  std::vector<Eigen::Vector3d> x = ws.world_position, y = x;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(2.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (auto& p : y) p = turn * p + Eigen::Vector3d(30, -2, 7);
  std::vector<double> a(57), b(57);
  feat.features(x.data(), a.data());
  feat.features(y.data(), b.data());
  for (int i = 0; i < 57; ++i) EXPECT_NEAR(a[i], b[i], 1e-12);
  // Hips at the origin of the features.
  EXPECT_EQ(a[0], 0.0);
  std::vector<double> c = a;
  for (int j = 0; j < 19; ++j) c[3 * j + 1] += 0.1;
  EXPECT_NEAR(posture_distance(a.data(), c.data(), 19), 0.1, 1e-15);
  const std::vector<double> ref = c;
  std::vector<double> q = a;
  q.insert(q.end(), c.begin(), c.end());
  const auto d = nearest_distances(q, ref, 19, 2);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_NEAR(d[0], 0.1, 1e-15);
  EXPECT_EQ(d[1], 0.0);
  EXPECT_NEAR(mean_pairwise_distance(q, 19), 0.1, 1e-15);
  EXPECT_EQ(median({3, 1, 2}), 2.0);
}

}  // namespace
}  // namespace vtmotion

#include "vtmotion/sample_goals.hpp"

namespace vtmotion {
namespace {

// Goals: the left hand at a point in front of the hips with both feet flat on the floor is met within 0.005 H
// by every posture, which stays inside every region; a point 1.6 H above the floor cannot be reached with the
// feet down (overhead reach is about 1.25 H): the hand's residual says so (more than 0.1 H left, the rest of
// the gap taken by feet lifted off the floor, whose residuals are reported too).
TEST(SampleGoals, ReachableGoalsMetUnreachableReported) {
  const MotionFile m = read_bvh(testing_data::data_file("cmu-mb/02_01.bvh"));
  const RegionModel model = read_default_model();
  const PostureSampler s(m, &model, {});
  const RegionPenaltyModel fields(model);
  const auto reach = parse_goals(R"({"goals": [{"joint": "LeftHand", "at": [4, -1, 5]}, {"feet_on_floor": true}]})", "g.json");
  const auto far = parse_goals(R"({"goals": [{"joint": "LeftHand", "at": [4, 23, 5]}, {"feet_on_floor": true}]})", "g.json");
  ASSERT_EQ(reach.size(), 2u);
  std::vector<double> ch(static_cast<std::size_t>(s.skeleton().channel_count()));
  for (int i = 0; i < 5; ++i) {
    SampleRandom r(4, static_cast<std::uint64_t>(i));
    SampleCounts c;
    s.sample(r, ch.data(), c);
    std::vector<double> a = ch, b = ch;
    const GoalSolveReport ra = solve_posture_goals(s, fields, reach, a.data());
    ASSERT_EQ(ra.goals.size(), 3u);  // the hand, the left foot, the right foot
    for (const auto& g : ra.goals) EXPECT_TRUE(g.met) << g.goal << " " << g.residual_h;
    EXPECT_TRUE(ra.verdict.outside.empty());
    // The hand is where asked (independent check by forward kinematics).
    KinematicsWorkspace<double> ws;
    forward_kinematics(s.skeleton(), a.data(), ws);
    EXPECT_LT((ws.world_position[*s.mapping().joint_of("LeftHand")] - Eigen::Vector3d(4, -1, 5)).norm(), 0.005 * s.body_height());
    const GoalSolveReport rb = solve_posture_goals(s, fields, far, b.data());
    EXPECT_FALSE(rb.goals[0].met);
    EXPECT_GT(rb.goals[0].residual_h, 0.1);
    // Hand and feet cannot all be within tolerance: the gap is shared, never hidden.
    EXPECT_GT(rb.goals[0].residual_h + std::max(rb.goals[1].residual_h, rb.goals[2].residual_h), 0.2);
  }
  EXPECT_THROW(parse_goals(R"({"goals": [{"joint": "LeftPaw", "at": [0, 0, 0]}]})", "g.json"), ParseError);
  EXPECT_THROW(parse_goals(R"({"goals": [{"joint": "LeftHand"}]})", "g.json"), ParseError);
  EXPECT_THROW(parse_goals(R"({"goals": [{"joint": "LeftHand", "at": [0, 0, 0], "speed": 1}]})", "g.json"), ParseError);
  try {
    parse_goals("{\n  \"goals\": [\n  }", "g.json");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("g.json:3:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vtmotion

#include "vtmotion/asf_amc.hpp"

namespace vtmotion {
namespace {

// The ASF limits box: on the skeleton read from 02.asf, every drawn posture's dofs (recovered from the written
// channels as M = C^-1 L C, ZYX) lie within the bone's limits line (lfemur: rx -160..20, ry -70..70, rz -60..70).
TEST(PostureSampler, AsfLimitsBoxStaysWithinTheLimits) {
  const auto asf_path = testing_data::data_file("cmu-asfamc/02.asf");
  const AsfSkeleton asf = read_asf(asf_path);
  const MotionFile m = read_asf_amc(asf_path, testing_data::data_file("cmu-asfamc/02_01.amc"));
  const ChannelBox box = channel_box_from_asf(m.skeleton, asf);
  EXPECT_GE(box.asf.size(), 20u);
  SampleOptions o;
  o.method = SampleMethod::box;
  o.box = &box;
  o.reject_outside = o.reject_self_intersection = false;
  const PostureSampler s(m, nullptr, o);
  SampleCounts c;
  const Motion out = s.sample_postures(50, c, 1);
  const auto femur = std::find_if(asf.bones.begin(), asf.bones.end(), [](const AsfBone& b) { return b.name == "lfemur"; });
  ASSERT_NE(femur, asf.bones.end());
  const int j = *m.skeleton.find("lfemur");
  const JointLayout& l = m.skeleton.layout(j);
  const auto order = *euler_order_from_axes(l.rotation_axis[0], l.rotation_axis[1], l.rotation_axis[2]);
  const Eigen::Matrix3d axis = asf_axis_rotation(femur->axis_deg, femur->axis_order);
  for (int f = 0; f < out.frame_count; ++f) {
    Eigen::Vector3d e;
    for (int k = 0; k < 3; ++k) e[k] = out.frame(f)[static_cast<std::size_t>(l.rotation_channel[k])];
    const Eigen::Matrix3d dofs = axis.transpose() * euler_to_matrix(order, e) * axis;
    const Eigen::Vector3d zyx = matrix_to_euler(EulerOrder::ZYX, dofs);  // (rz, ry, rx)
    EXPECT_GE(zyx[2], -160 - 1e-9);
    EXPECT_LE(zyx[2], 20 + 1e-9);
    EXPECT_GE(zyx[1], -70 - 1e-9);
    EXPECT_LE(zyx[1], 70 + 1e-9);
    EXPECT_GE(zyx[0], -60 - 1e-9);
    EXPECT_LE(zyx[0], 70 + 1e-9);
  }
}

}  // namespace
}  // namespace vtmotion
