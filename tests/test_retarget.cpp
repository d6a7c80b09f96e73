// Retargeting: every cost functor's derivatives, body scaling, contacts on a real walk, identity and
// scaled retargets measured on the output's own forward kinematics, bad inputs.
#include <gtest/gtest.h>

#include <ceres/gradient_checker.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "vtmotion/body_scale.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/foot_contact.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/retarget.hpp"
#include "vtmotion/retarget_costs.hpp"

namespace fs = std::filesystem;
using namespace vtmotion;

namespace {

const fs::path kExamples = fs::path(VTMOTION_SOURCE_DIR) / "examples";

MotionFile walk() { return read_bvh(kExamples / "02_01.bvh"); }

// Checks a cost function's Jacobians against finite differences at the given parameters.
void expect_gradients_ok(ceres::CostFunction* cost, std::vector<std::vector<double>> params) {
  std::unique_ptr<ceres::CostFunction> owned(cost);
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-6;  // inside one texel of a region field (C2, not C3 across texels)
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(cost, no_manifolds, nd);
  std::vector<double*> ptrs;
  for (auto& p : params) ptrs.push_back(p.data());
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(ptrs.data(), 1e-6, &results)) << results.error_log;
  // The residual is not trivially zero (the check must be able to fail).
  double sq = 0;
  for (double r : results.residuals) sq += r * r;
  EXPECT_GT(sq, 1e-8);
}

RetargetFrameRotations some_rotations() {
  RetargetFrameRotations r;
  r.initial_world_from_joint = {Eigen::Matrix3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())),
                                Eigen::Matrix3d(Eigen::AngleAxisd(-0.7, Eigen::Vector3d(0, 1, 0))),
                                Eigen::Matrix3d(Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 0, 1).normalized()))};
  return r;
}

PointModel chain_point() {
  PointModel p;
  p.uses_root = true;
  p.fixed = Eigen::Vector3d(0.1, 0.2, -0.3);
  p.terms = {{0, Eigen::Vector3d(0.0, -4.0, 0.5)}, {2, Eigen::Vector3d(0.3, -3.5, 0.1)}};
  return p;
}

}  // namespace

TEST(RetargetCosts, BoneDirectionDerivatives) {
  const auto rot = some_rotations();
  const Eigen::Vector3d goal = Eigen::Vector3d(0.2, -1, 0.1).normalized();
  const double w = 2.0;
  expect_gradients_ok(BoneDirectionCost::Create(&rot, 1, Eigen::Vector3d(0.1, -2, 0.3), &goal, &w),
                      {{0.05, -0.1, 0.2}});
}

TEST(RetargetCosts, PointGoalDerivativesAndBlocks) {
  const auto rot = some_rotations();
  const Eigen::Vector3d goal(1, -6, 2);
  const double w = 5.0;
  PointBlocks b;
  auto* cost = PointGoalCost::Create(&rot, chain_point(), 3, &goal, &w, 170.0, &b);
  ASSERT_EQ(b.root_param, 0);
  ASSERT_EQ(b.slots, (std::vector<int>{0, 2}));
  EXPECT_EQ(cost->parameter_block_sizes().size(), 3u);
  expect_gradients_ok(cost, {{0.5, 1.0, -0.2}, {0.1, 0.2, -0.1}, {-0.3, 0.05, 0.2}});
}

TEST(RetargetCosts, PointGoalResidualIsTheHandComputedOffset) {
  // At zero corrections the point is t + fixed + sum W0 a; residual = sqrt(w) (x - goal) / H.
  const auto rot = some_rotations();
  const PointModel p = chain_point();
  const Eigen::Vector3d t(0.5, 1.0, -0.2);
  const Eigen::Vector3d x = t + p.fixed + rot.initial_world_from_joint[0] * p.terms[0].a +
                            rot.initial_world_from_joint[2] * p.terms[1].a;
  const Eigen::Vector3d goal = x + Eigen::Vector3d(0.0, 0.0, 1.7);
  const double w = 4.0;
  PointBlocks b;
  std::unique_ptr<ceres::CostFunction> cost(PointGoalCost::Create(&rot, p, 3, &goal, &w, 10.0, &b));
  double zero_a[3] = {0, 0, 0}, zero_b[3] = {0, 0, 0};
  const double* params[] = {t.data(), zero_a, zero_b};
  double r[3];
  ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
  EXPECT_NEAR(r[0], 0.0, 1e-12);
  EXPECT_NEAR(r[1], 0.0, 1e-12);
  EXPECT_NEAR(r[2], 2.0 * -1.7 / 10.0, 1e-12);
}

TEST(RetargetCosts, FloorDerivativesBelowTheFloorAndZeroAbove) {
  const auto rot = some_rotations();
  const Eigen::Vector3d up(0, 1, 0);
  PointBlocks b;
  // A floor at 100 puts the point about 1 H below it (past the soft zone, on the linear part).
  const double fw = 10.0;
  expect_gradients_ok(FloorCost::Create(&rot, chain_point(), 3, up, 100.0, &fw, 100.0, &b),
                      {{0.0, 7.0, 0.0}, {0.01, 0.02, 0.0}, {0.0, 0.01, 0.02}});
  std::unique_ptr<ceres::CostFunction> cost(FloorCost::Create(&rot, chain_point(), 3, up, -100.0, &fw, 100.0, &b));
  double t[3] = {0, 0, 0}, a[3] = {0, 0, 0}, c[3] = {0, 0, 0};
  const double* params[] = {t, a, c};
  double r = -1;
  ASSERT_TRUE(cost->Evaluate(params, &r, nullptr));
  EXPECT_EQ(r, 0.0);
}

TEST(RetargetCosts, FeasibilityDerivativesOutsideARegion) {
  // A region: zeta in [40, 80) x omega in [100, 160) on 10-degree bins.
  const int zb = 18, ob = 36;
  std::vector<std::uint8_t> inside(static_cast<std::size_t>(zb * ob), 0);
  for (int z = 4; z < 8; ++z)
    for (int w = 10; w < 16; ++w) inside[static_cast<std::size_t>(z * ob + w)] = 1;
  auto field = std::make_shared<RegionDistanceField>(inside, zb, ob, 10.0);
  const auto rot = some_rotations();
  // r3, r2, r1, v as chains of slots 0, 1, 2 (relative, no root).
  std::array<PointModel, 4> pts;
  pts[0].terms = {{0, Eigen::Vector3d(0, 0, 0)}};
  pts[1].terms = {{0, Eigen::Vector3d(0, 2, 0)}};
  pts[2].terms = {{0, Eigen::Vector3d(0, 2, 0)}, {1, Eigen::Vector3d(1.5, 0.5, 0)}};
  pts[3].terms = {{0, Eigen::Vector3d(0, 2, 0)}, {1, Eigen::Vector3d(1.5, 0.5, 0)}, {2, Eigen::Vector3d(0.2, 0.4, 1.0)}};
  PointBlocks b;
  auto* cost = FeasibilityCost::Create(&rot, pts, 3, field, {}, 3.0, &b);
  EXPECT_EQ(b.root_param, -1);
  expect_gradients_ok(cost, {{0.02, 0.01, -0.03}, {0.1, -0.05, 0.02}, {0.05, 0.2, -0.1}});
}

TEST(RetargetCosts, SmoothnessDerivatives) {
  const Eigen::Vector3d prev(0.1, 0.0, -0.1), prev2(0.05, 0.02, -0.2), step(0.01, 0.0, 0.02), tprev(1, 2, 3);
  const double wv = 2.0, wa = 1.0, wr = 50.0;
  expect_gradients_ok(RotationSmoothnessCost::Create(&prev, &prev2, &wv, &wa), {{0.3, -0.1, 0.2}});
  expect_gradients_ok(RootSmoothnessCost::Create(&tprev, &step, &wr, 150.0), {{1.2, 2.1, 2.9}});
  expect_gradients_ok(CorrectionPriorCost::Create(0.5), {{0.3, -0.1, 0.2}});
}

TEST(BodyScale, ParsesSpecsAndRejectsBadOnes) {
  const auto f = parse_scale_spec("thigh=1.4,shin=0.8,arms=0.7");
  EXPECT_DOUBLE_EQ(f.at("thigh"), 1.4);
  EXPECT_DOUBLE_EQ(f.at("shin"), 0.8);
  EXPECT_DOUBLE_EQ(f.at("forearm"), 0.7);
  EXPECT_DOUBLE_EQ(f.at("hand"), 0.7);
  EXPECT_EQ(f.count("spine"), 0u);
  EXPECT_EQ(parse_scale_spec("all=2").size(), body_segment_names().size());
  EXPECT_THROW(parse_scale_spec("knee=2"), Error);
  EXPECT_THROW(parse_scale_spec("thigh=-1"), Error);
  EXPECT_THROW(parse_scale_spec("thigh=1x"), Error);
  EXPECT_THROW(parse_scale_spec("thigh"), Error);
  EXPECT_THROW(parse_scale_spec(""), Error);
}

TEST(BodyScale, ScalesTheNamedSegmentsOnly) {
  const MotionFile m = walk();
  const HumanoidMapping map = map_humanoid(m.skeleton);
  const Skeleton s = scale_skeleton(m.skeleton, map, parse_scale_spec("thigh=1.4,shin=0.8"));
  const BodyMeasures a = body_measures(m.skeleton, map), b = body_measures(s, map);
  const int leg = *map.joint_of("LeftLeg"), foot = *map.joint_of("LeftFoot"), arm = *map.joint_of("LeftForeArm");
  EXPECT_NEAR(s.joint(leg).offset.norm(), 1.4 * m.skeleton.joint(leg).offset.norm(), 1e-12);
  EXPECT_NEAR(s.joint(foot).offset.norm(), 0.8 * m.skeleton.joint(foot).offset.norm(), 1e-12);
  EXPECT_NEAR(s.joint(arm).offset.norm(), m.skeleton.joint(arm).offset.norm(), 1e-12);
  // L = thigh + shin, by hand from the offsets.
  const double thigh = m.skeleton.joint(leg).offset.norm(), shin = m.skeleton.joint(foot).offset.norm();
  EXPECT_NEAR(b.leg_length / a.leg_length, (1.4 * thigh + 0.8 * shin) / (thigh + shin), 0.01);
}

TEST(FootContacts, AlternateOnARealWalkAndAgreeAt60Fps) {
  const MotionFile m = walk();
  const HumanoidMapping map = map_humanoid(m.skeleton);
  const BodyMeasures b = body_measures(m.skeleton, map);
  auto contacts_at = [&](int step) {
    std::vector<std::string> names = {"LeftFoot", "RightFoot"};
    std::vector<std::vector<Eigen::Vector3d>> pos(2);
    std::vector<std::vector<Eigen::Vector3d>> all;
    KinematicsWorkspace<double> ws;
    for (int f = 0; f < m.motion.frame_count; f += step) {
      forward_kinematics(m.skeleton, m.motion.frame(f).data(), ws);
      pos[0].push_back(ws.world_position[*map.joint_of("LeftFoot")]);
      pos[1].push_back(ws.world_position[*map.joint_of("RightFoot")]);
      all.push_back(ws.world_position);
    }
    std::vector<char> skip(pos[0].size(), 0);
    skip[0] = first_frame_is_added_pose(all, b.body_height) ? 1 : 0;
    EXPECT_EQ(skip[0], 1) << "02_01 starts with the cgspeed T-pose";
    return detect_foot_contacts(names, {0, 0}, pos, Eigen::Vector3d::UnitY(), b.body_height,
                                m.motion.frame_time * step, skip, {});
  };
  const auto c120 = contacts_at(1), c60 = contacts_at(2);
  std::printf("contacts 120 fps: left %.1f%% (%zu runs), right %.1f%% (%zu runs); 60 fps: %.1f%%, %.1f%%\n",
              100 * c120[0].share(), c120[0].runs.size(), 100 * c120[1].share(), c120[1].runs.size(),
              100 * c60[0].share(), 100 * c60[1].share());
  for (int k = 0; k < 2; ++k) {
    EXPECT_GE(c120[k].runs.size(), 2u);
    EXPECT_GT(c120[k].share(), 0.25);
    EXPECT_LT(c120[k].share(), 0.75);
    EXPECT_NEAR(c120[k].share(), c60[k].share(), 0.04);
  }
  // Alternating: at mid-stance of each left run the right foot is mostly off the floor somewhere in it.
  int frames_both_off = 0;
  for (std::size_t f = 1; f < c120[0].in_contact.size(); ++f)
    frames_both_off += !c120[0].in_contact[f] && !c120[1].in_contact[f];
  EXPECT_LT(frames_both_off, static_cast<int>(0.15 * c120[0].in_contact.size()));
  bool left_only = false, right_only = false;
  for (std::size_t f = 1; f < c120[0].in_contact.size(); ++f) {
    left_only |= c120[0].in_contact[f] && !c120[1].in_contact[f];
    right_only |= !c120[0].in_contact[f] && c120[1].in_contact[f];
  }
  EXPECT_TRUE(left_only && right_only);
}

namespace {

std::vector<Eigen::Vector3d> positions_of(const Skeleton& s, const Motion& m, int f) {
  KinematicsWorkspace<double> ws;
  forward_kinematics(s, m.frame(f).data(), ws);
  return ws.world_position;
}

}  // namespace

TEST(Retarget, IdentityMorphologyReproducesTheSource) {
  const MotionFile m = walk();
  const double h = m.skeleton.rest_height();
  for (RetargetMethod method : {RetargetMethod::copy, RetargetMethod::ik}) {
    RetargetOptions o;
    o.method = method;
    o.contacts = false;
    o.frames = {0, 60, 1};
    const RetargetResult r = retarget(m, m, o);
    ASSERT_EQ(r.motion.frame_count, 60);
    double worst = 0;
    const HumanoidMapping map = map_humanoid(m.skeleton);
    for (int f = 0; f < 60; ++f) {
      const auto a = positions_of(m.skeleton, m.motion, f), b = positions_of(r.skeleton, r.motion, f);
      for (int j = 0; j < m.skeleton.joint_count(); ++j)
        if (!map.canonical_of_joint[j].empty()) worst = std::max(worst, (a[j] - b[j]).norm());
    }
    EXPECT_LT(worst, 1e-6 * h) << to_string(method) << ": worst " << worst;
  }
}

TEST(Retarget, ScaledBodyKeepsPlantedFeetStill) {
  const MotionFile m = walk();
  const HumanoidMapping map = map_humanoid(m.skeleton);
  MotionFile target;
  target.skeleton = scale_skeleton(m.skeleton, map, parse_scale_spec("thigh=1.4,shin=0.8"));
  RetargetOptions o;
  o.method = RetargetMethod::ik;
  const RetargetResult r = retarget(m, target, o);
  const BodyMeasures bt = body_measures(target.skeleton, map);
  // Contacts as the library saw them on the source, plant drift measured here from the output's FK.
  const HumanoidMapping mt = map_humanoid(r.skeleton);
  int runs = 0;
  double worst = 0;
  for (const auto& c : r.summary.contacts) {
    ASSERT_GT(c.runs, 0) << c.joint;
    runs += c.runs;
  }
  // Recompute with detect_foot_contacts on the source, independent of the summary's numbers.
  KinematicsWorkspace<double> ws;
  std::vector<std::vector<Eigen::Vector3d>> src(2), all;
  std::vector<std::vector<Eigen::Vector3d>> out(2);
  const int lf = *map.joint_of("LeftFoot"), rf = *map.joint_of("RightFoot");
  for (int f = 0; f < m.motion.frame_count; ++f) {
    forward_kinematics(m.skeleton, m.motion.frame(f).data(), ws);
    src[0].push_back(ws.world_position[lf]);
    src[1].push_back(ws.world_position[rf]);
    all.push_back(ws.world_position);
    const auto p = positions_of(r.skeleton, r.motion, f);
    out[0].push_back(p[*mt.joint_of("LeftFoot")]);
    out[1].push_back(p[*mt.joint_of("RightFoot")]);
  }
  std::vector<char> skip(src[0].size(), 0);
  skip[0] = 1;
  const auto contacts = detect_foot_contacts({"LeftFoot", "RightFoot"}, {0, 0}, src, Eigen::Vector3d::UnitY(),
                                             body_measures(m.skeleton, map).body_height, m.motion.frame_time, skip, {});
  double copy_like = 0;
  for (int k = 0; k < 2; ++k)
    for (const auto& run : contacts[k].runs)
      for (int f = run.first; f < run.second; ++f) {
        Eigen::Vector3d d = out[k][f] - out[k][run.first];
        d.y() = 0;
        worst = std::max(worst, d.norm() / bt.leg_length);
        Eigen::Vector3d s = src[k][f] - src[k][run.first];
        s.y() = 0;
        copy_like = std::max(copy_like, s.norm() / body_measures(m.skeleton, map).leg_length);
      }
  std::printf("planted feet: %d runs, worst drift %.4f L (source itself %.4f L)\n", runs, worst, copy_like);
  EXPECT_LT(worst, 0.005);
  EXPECT_LT(worst, copy_like);  // the source's own capture drifts more than the planted output
  // Bone lengths: the output carries the target's offsets exactly.
  for (int j = 0; j < r.skeleton.joint_count(); ++j)
    EXPECT_EQ(r.skeleton.joint(j).offset, target.skeleton.joint(j).offset);
}

TEST(Retarget, EulerAnglesAreContinuous) {
  const MotionFile m = walk();
  RetargetOptions o;
  o.method = RetargetMethod::ik;
  MotionFile target;
  target.skeleton = scale_skeleton(m.skeleton, map_humanoid(m.skeleton), parse_scale_spec("all=1.25"));
  const RetargetResult r = retarget(m, target, o);
  double worst = 0;
  for (int f = 2; f < r.motion.frame_count; ++f)
    for (int j = 0; j < r.skeleton.joint_count(); ++j) {
      const auto& l = r.skeleton.layout(j);
      for (int k = 0; k < l.rotation_count; ++k) {
        const int c = l.rotation_channel[k];
        worst = std::max(worst, std::abs(r.motion.frame(f)[c] - r.motion.frame(f - 1)[c]));
      }
    }
  EXPECT_LT(worst, 30.0);  // no 360-degree (or 180-degree twin) jumps between frames 1..N
}

TEST(Retarget, BadInputsGiveClearErrors) {
  const MotionFile m = walk();
  // A skeleton without legs.
  std::vector<Joint> joints;
  Joint root;
  root.name = "Hips";
  root.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition, Channel::Zrotation, Channel::Xrotation,
                   Channel::Yrotation};
  joints.push_back(root);
  Joint spine;
  spine.name = "Spine";
  spine.parent = 0;
  spine.offset = {0, 10, 0};
  spine.channels = {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
  spine.first_channel = 6;
  joints.push_back(spine);
  Joint head = spine;
  head.name = "Head";
  head.parent = 1;
  head.first_channel = 9;
  head.end_sites = {{0, 5, 0}};
  joints.push_back(head);
  MotionFile legless;
  legless.skeleton = Skeleton(joints);
  legless.source = "legless.bvh";
  try {
    retarget(m, legless);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("LeftUpLeg"), std::string::npos) << w;
    EXPECT_NE(w.find("target"), std::string::npos) << w;
  }
  // NaN in the source.
  MotionFile bad = m;
  bad.motion.values[static_cast<std::size_t>(5 * bad.motion.channel_count + 4)] = std::nan("");
  try {
    retarget(bad, m);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 5"), std::string::npos) << e.what();
  }
  // vt without a model.
  RetargetOptions o;
  o.method = RetargetMethod::vt;
  EXPECT_THROW(retarget(m, m, o), Error);
}

TEST(Retarget, WeightsParse) {
  RetargetWeights w;
  parse_weights("contact=10,feasibility=2.5", w);
  EXPECT_EQ(w.contact, 10);
  EXPECT_EQ(w.feasibility, 2.5);
  EXPECT_THROW(parse_weights("nosuch=1", w), Error);
  EXPECT_THROW(parse_weights("pose=-1", w), Error);
  EXPECT_THROW(parse_weights("pose", w), Error);
}

TEST(RetargetCli, BadTargetWritesNoOutput) {
  const fs::path dir = fs::temp_directory_path() / "vtmotion_retarget_cli";
  fs::create_directories(dir);
  const fs::path out = dir / "out.bvh";
  fs::remove(out);
  {
    std::ofstream f(dir / "legless.bvh");
    f << "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
         "Yrotation\n JOINT Head\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n"
         "   OFFSET 0 5 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.0083333\n0 0 0 0 0 0 0 0 0\n";
  }
  const std::string cmd = std::string(VTMOTION_CLI) + " retarget " + (kExamples / "02_01.bvh").string() +
                          " --target " + (dir / "legless.bvh").string() + " --method ik -o " + out.string() +
                          " 2> " + (dir / "err.txt").string();
  const int rc = std::system(cmd.c_str());
  EXPECT_NE(rc, 0);
  EXPECT_FALSE(fs::exists(out));
  std::ifstream e(dir / "err.txt");
  const std::string err((std::istreambuf_iterator<char>(e)), std::istreambuf_iterator<char>());
  EXPECT_NE(err.find("LeftUpLeg"), std::string::npos) << err;
  // Output equal to the input is refused.
  fs::copy_file(kExamples / "02_01.bvh", dir / "same.bvh", fs::copy_options::overwrite_existing);
  const auto before = fs::file_size(dir / "same.bvh");
  const std::string same = std::string(VTMOTION_CLI) + " retarget " + (dir / "same.bvh").string() +
                           " --scale all=1.1 --method copy -o " + (dir / "same.bvh").string() + " 2>/dev/null";
  EXPECT_NE(std::system(same.c_str()), 0);
  EXPECT_EQ(fs::file_size(dir / "same.bvh"), before);
}

TEST(Retarget, RefusesANonHumanoidTarget) {
  const fs::path elephant = fs::path(VTMOTION_SHARED_DIR) / "data" / "other-rigs" / "Elephant_idle1.bvh";
  if (!fs::exists(elephant)) GTEST_SKIP() << elephant << " not found (shared data)";
  const MotionFile m = walk();
  const MotionFile e = read_bvh(elephant);
  try {
    retarget(m, e);
    FAIL() << "the elephant was accepted";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("not a humanoid"), std::string::npos) << err.what();
  }
}
