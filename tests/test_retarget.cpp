// Retargeting: every cost functor's derivatives, body scaling, contacts on a real walk, identity and
// scaled retargets measured on the output's own forward kinematics, bad inputs.
#include <gtest/gtest.h>

#include <ceres/gradient_checker.h>

#include <array>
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
#include "test_data.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/region_penalty.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/metrics.hpp"
#include "vtmotion/filmstrip.hpp"
#include <nlohmann/json.hpp>
#include <unistd.h>
#include <algorithm>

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

// The one contact rule (DOMAIN 6) on cmu-mb/02_01: a foot is in contact when its ankle or toe is;
// DOMAIN gives alternating contacts of 57% and 41% of frames, the same at 60 and 120 fps.
TEST(FootContacts, AlternateOnARealWalkAndAgreeAt60Fps) {
  const MotionFile m = walk();
  const HumanoidMapping map = map_humanoid(m.skeleton);
  const BodyMeasures b = body_measures(m.skeleton, map);
  struct Feet {
    std::array<std::vector<char>, 2> in_contact;  // per side: ankle or toe
    std::array<double, 2> share{0, 0};            // of the motion frames
    std::array<int, 2> runs{0, 0};
  };
  auto contacts_at = [&](int step) {
    const std::vector<std::string> names = {"LeftFoot", "RightFoot", "LeftToeBase", "RightToeBase"};
    std::vector<std::vector<Eigen::Vector3d>> pos(4);
    std::vector<std::vector<Eigen::Vector3d>> all;
    KinematicsWorkspace<double> ws;
    for (int f = 0; f < m.motion.frame_count; f += step) {
      forward_kinematics(m.skeleton, m.motion.frame(f).data(), ws);
      for (int k = 0; k < 4; ++k) pos[k].push_back(ws.world_position[*map.joint_of(names[k])]);
      all.push_back(ws.world_position);
    }
    std::vector<char> skip(pos[0].size(), 0);
    skip[0] = first_frame_is_added_pose(all, b.body_height) ? 1 : 0;
    EXPECT_EQ(skip[0], 1) << "02_01 starts with the cgspeed T-pose";
    const auto c = detect_foot_contacts(names, {0, 0, 1, 1}, pos, Eigen::Vector3d::UnitY(), b.body_height,
                                        m.motion.frame_time * step, skip, {});
    Feet feet;
    const int frames = static_cast<int>(pos[0].size());
    for (int side = 0; side < 2; ++side) {
      feet.in_contact[side].assign(static_cast<std::size_t>(frames), 0);
      for (int f = 0; f < frames; ++f) feet.in_contact[side][f] = c[side].in_contact[f] || c[side + 2].in_contact[f];
      feet.share[side] = std::count(feet.in_contact[side].begin(), feet.in_contact[side].end(), 1) / double(frames - 1);
      feet.runs[side] = static_cast<int>(contact_runs(feet.in_contact[side], m.motion.frame_time * step).size());
    }
    return feet;
  };
  const Feet c120 = contacts_at(1), c60 = contacts_at(2);
  std::printf("contacts 120 fps: left %.1f%% (%d runs), right %.1f%% (%d runs); 60 fps: %.1f%%, %.1f%%\n",
              100 * c120.share[0], c120.runs[0], 100 * c120.share[1], c120.runs[1], 100 * c60.share[0], 100 * c60.share[1]);
  EXPECT_NEAR(c120.share[0], 0.57, 0.01);
  EXPECT_NEAR(c120.share[1], 0.41, 0.01);
  for (int k = 0; k < 2; ++k) {
    EXPECT_GE(c120.runs[k], 2);
    EXPECT_NEAR(c120.share[k], c60.share[k], 0.02);
  }
  // Alternating: both feet off the floor in few frames, and each foot alone on it somewhere.
  int frames_both_off = 0;
  bool left_only = false, right_only = false;
  for (std::size_t f = 1; f < c120.in_contact[0].size(); ++f) {
    frames_both_off += !c120.in_contact[0][f] && !c120.in_contact[1][f];
    left_only |= c120.in_contact[0][f] && !c120.in_contact[1][f];
    right_only |= !c120.in_contact[0][f] && c120.in_contact[1][f];
  }
  EXPECT_LT(frames_both_off, static_cast<int>(0.15 * c120.in_contact[0].size()));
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

// The summary's figures are those of `vtmotion score` on the written file (the same code), and frames
// without convergence are reported on standard error (02_01 onto the knee-shift body leaves a few).
TEST(RetargetCli, TheSummaryIsTheScoreOfTheWrittenFile) {
  const fs::path dir = fs::temp_directory_path() / ("vtmotion_retarget_summary_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path out = dir / "out.bvh", summary = dir / "s.json", score = dir / "score.json", err = dir / "err.txt";
  const std::string walk_file = (kExamples / "02_01.bvh").string();
  const std::string cmd = std::string(VTMOTION_CLI) + " retarget " + walk_file + " --scale thigh=1.4,shin=0.8 --method ik -o " +
                          out.string() + " --summary " + summary.string() + " > " + (dir / "line.txt").string() + " 2> " +
                          err.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  ASSERT_EQ(std::system((std::string(VTMOTION_CLI) + " score " + walk_file + " " + out.string() +
                         " --time-offset 0 --json --no-model > " + score.string())
                            .c_str()),
            0);
  auto read = [](const fs::path& p) {
    std::ifstream f(p);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  };
  const nlohmann::json s = nlohmann::json::parse(read(summary)), c = nlohmann::json::parse(read(score));
  ASSERT_TRUE(s.contains("score")) << s.dump();
  for (const char* k : {"drift_mean_L", "drift_max_L", "sliding_mean_H_per_s"})
    EXPECT_DOUBLE_EQ(s["score"]["output_plant"][k].get<double>(), c["output_plant"][k].get<double>()) << k;
  EXPECT_DOUBLE_EQ(s["score"]["jerk"]["ratio"].get<double>(), c["jerk"]["ratio"].get<double>());
  EXPECT_EQ(s["score"]["pose_fidelity"], c["pose_fidelity"]);
  const std::string line = read(dir / "line.txt");
  char drift[32];
  std::snprintf(drift, sizeof drift, "plant drift %.4f L", c["output_plant"]["drift_mean_L"].get<double>());
  EXPECT_NE(line.find(drift), std::string::npos) << line;
  const int unconverged = s["unconverged_frames"].get<int>();
  ASSERT_GT(unconverged, 0) << "the case no longer leaves frames at the cap: pick another";
  EXPECT_NE(read(err).find("warning: " + out.string() + ": " + std::to_string(unconverged) + " of 344 frames stopped at the "
                           "iteration cap (15) without converging"),
            std::string::npos)
      << read(err);
  fs::remove_all(dir);
}

// The written file keeps the target's channel list (Bandai Namco: six channels on every joint); with
// --minimal-channels position channels stay only where they vary (the root, and Hips which carry the walk).
TEST(RetargetCli, ChannelListOfTheTargetOrMinimal) {
  const fs::path dir = fs::temp_directory_path() / ("vtmotion_retarget_channels_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path target = testing_data::synthetic_file("bandai_02_01.bvh");
  const MotionFile t = read_bvh(target);
  for (const bool minimal : {false, true}) {
    SCOPED_TRACE(minimal ? "minimal" : "target's");
    const fs::path out = dir / (minimal ? "min.bvh" : "keep.bvh");
    const std::string cmd = std::string(VTMOTION_CLI) + " retarget " + (kExamples / "02_01.bvh").string() + " --target " +
                            target.string() + " --method ik --frames 1:21 -o " + out.string() +
                            (minimal ? " --minimal-channels" : "") + " > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const MotionFile o = read_bvh(out);
    ASSERT_EQ(o.skeleton.joint_count(), t.skeleton.joint_count());
    int with_position = 0;
    for (int j = 0; j < o.skeleton.joint_count(); ++j) {
      with_position += o.skeleton.layout(j).has_position();
      if (!minimal) {
        EXPECT_EQ(o.skeleton.joint(j).channels, t.skeleton.joint(j).channels) << t.skeleton.joint(j).name;
      }
    }
    EXPECT_EQ(with_position, minimal ? 2 : t.skeleton.joint_count());
  }
  fs::remove_all(dir);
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

// The synthetic rigs (tests/data/synthetic) carry 02_01's motion exactly, on other names, rest poses, local
// axes and an extra root joint (tests/test_fixtures.cpp): retargeting 02_01 onto one of them must give back
// that rig's own frames, up to where the body stands (the output is scaled about the ground point under
// the source's hips at the first frame, the rig's frames about the capture's origin: one horizontal shift).
// With no contacts nothing pulls away from the source's directions: <= 1e-6 H on every mapped joint, every
// bridge (Bandai Namco's HipJoint_L) and the root joints above the hips, with every method (measured
// 1e-9 H). Joints the profile does not map below a hand without a mapped finger (Bandai Namco's profile maps
// no fingers; the fixture has CMU's) turn with the hand, which copies the source's rotation through the
// reference postures: 0.02 H.
TEST(Retarget, EveryMethodReproducesTheGroundTruthOfEveryFixtureRig) {
  const MotionFile src = walk();
  const RegionModel model = read_region_model(fs::path(VTMOTION_SOURCE_DIR) / "constraints" / "default-model.json");
  const RegionPenaltyModel fields(model);
  struct Case {
    RetargetMethod method;
    double tolerance_h;
  };
  for (const char* rig : {"mixamo_02_01.bvh", "ccbase_02_01.bvh", "daz_02_01.bvh", "bandai_02_01.bvh"}) {
    const MotionFile target = read_bvh(testing_data::synthetic_file(rig));
    const HumanoidMapping map = map_humanoid(target.skeleton);
    const double h = body_measures(target.skeleton, map).body_height;
    for (const Case c : {Case{RetargetMethod::ik, 1e-6}, Case{RetargetMethod::copy, 1e-6}, Case{RetargetMethod::vt, 1e-6}}) {
      SCOPED_TRACE(std::string(rig) + " " + std::string(to_string(c.method)));
      RetargetOptions o;
      o.method = c.method;
      o.contacts = false;
      o.frames = {1, 13, 1};
      o.model = &model;
      o.fields = &fields;
      const RetargetResult r = retarget(src, target, o);
      ASSERT_EQ(r.motion.frame_count, 12);
      const int hips = *map.joint_of("Hips");
      const Eigen::Vector3d shift = positions_of(r.skeleton, r.motion, 0)[hips] - positions_of(target.skeleton, target.motion, 1)[hips];
      EXPECT_LT(std::abs(shift.y()), 1e-6 * h) << "the shift is horizontal";
      // The output stands where the source stands: its hips' ground point is the source's.
      const Eigen::Vector3d src_hips = positions_of(src.skeleton, src.motion, 1)[*map_humanoid(src.skeleton).joint_of("Hips")];
      const Eigen::Vector3d out_hips = positions_of(r.skeleton, r.motion, 0)[hips];
      EXPECT_NEAR(out_hips.x(), src_hips.x(), 1e-6 * h);
      EXPECT_NEAR(out_hips.z(), src_hips.z(), 1e-6 * h);
      const auto& unmapped = r.summary.target_unmapped;
      double worst = 0, worst_loose = 0;
      std::string worst_joint;
      for (int f = 0; f < 12; ++f) {
        const auto want = positions_of(target.skeleton, target.motion, f + 1), got = positions_of(r.skeleton, r.motion, f);
        for (int j = 0; j < target.skeleton.joint_count(); ++j) {
          // A root joint that stays where the rig's frames hold it (Bandai Namco's joint_Root) is not shifted.
          const bool body = target.skeleton.in_body(j);
          const double d = (want[j] + (body ? shift : Eigen::Vector3d::Zero()) - got[j]).norm();
          const bool loose = body && std::find(unmapped.begin(), unmapped.end(), target.skeleton.joint(j).name) != unmapped.end();
          if (loose) {
            worst_loose = std::max(worst_loose, d);
          } else if (d > worst) {
            worst = d;
            worst_joint = target.skeleton.joint(j).name;
          }
        }
      }
      EXPECT_LT(worst, c.tolerance_h * h) << "worst " << worst / h << " H at " << worst_joint;
      EXPECT_LT(worst_loose, 0.03 * h);
      std::printf("%s %s: worst %.3g H at %s; joints without a mapping %.3g H\n", rig, std::string(to_string(c.method)).c_str(),
                  worst / h, worst_joint.c_str(), worst_loose / h);
    }
  }
}

namespace {

// Median of the angle (degrees) between the source's and the output's hand-to-index-finger directions.
double median_hand_angle(const MotionFile& src, const RetargetResult& r, int first_frame, const char* side) {
  const HumanoidMapping ms = map_humanoid(src.skeleton), mo = map_humanoid(r.skeleton);
  const std::string hand = std::string(side) + "Hand", index = std::string(side) + "HandIndex1";
  std::vector<double> angles;
  for (int f = 0; f < r.motion.frame_count; ++f) {
    const auto a = positions_of(src.skeleton, src.motion, first_frame + f), b = positions_of(r.skeleton, r.motion, f);
    const Eigen::Vector3d ds = a[*ms.joint_of(index)] - a[*ms.joint_of(hand)];
    const Eigen::Vector3d dout = b[*mo.joint_of(index)] - b[*mo.joint_of(hand)];
    angles.push_back(std::atan2(ds.cross(dout).norm(), ds.dot(dout)) * 180 / M_PI);
  }
  std::sort(angles.begin(), angles.end());
  return angles[angles.size() / 2];
}

}  // namespace

// CC_Base lists R_Thumb1 before R_Index1 under the right hand, the reverse of the left: the hand's bone
// must aim at the same finger on both sides (it aimed at the thumb on the right, 70 degrees off).
TEST(Retarget, BothHandsOfCCBaseFollowTheSource) {
  const fs::path cc = testing_data::data_file("cmu-ccbase/002_01.bvh");
  if (!fs::exists(cc)) GTEST_SKIP() << "needs ../shared/data/cmu-ccbase (not in the project)";
  const MotionFile src = walk(), target = read_bvh(cc);
  RetargetOptions o;
  o.method = RetargetMethod::ik;
  o.frames = {1, 25, 1};
  const RetargetResult r = retarget(src, target, o);
  const double left = median_hand_angle(src, r, 1, "Left"), right = median_hand_angle(src, r, 1, "Right");
  std::printf("CC_Base hand to index finger against the source: left %.3f, right %.3f degrees (median)\n", left, right);
  EXPECT_LT(left, 1.0);
  EXPECT_LT(right, 1.0);
}

// A joint above the hips keeps the target's convention, and every joint keeps the target's channel list
// once written: CC_Base's RL_BoneRoot on the floor under the hips, turned as in the target's frames;
// Bandai Namco's joint_Root where its frames hold it (the origin), the walk in Hips' position channels.
TEST(Retarget, RootJointsAndChannelsFollowTheTargetRig) {
  const fs::path cc = testing_data::data_file("cmu-ccbase/002_01.bvh");
  const fs::path bandai = fs::path(VTMOTION_SHARED_DIR) / "data" / "bandai-namco" / "dataset-1_walk_normal_001.bvh";
  if (!fs::exists(cc) || !fs::exists(bandai)) GTEST_SKIP() << "needs ../shared/data (cmu-ccbase, bandai-namco)";
  const MotionFile src = walk();
  for (const fs::path& file : {cc, bandai}) {
    SCOPED_TRACE(file.filename().string());
    const MotionFile target = read_bvh(file);
    RetargetOptions o;
    o.method = RetargetMethod::ik;
    o.frames = {1, 31, 1};
    const RetargetResult r = retarget(src, target, o);
    const MotionFile back = parse_bvh(write_bvh(r.skeleton, r.motion, retarget_write_options()), "out.bvh");
    ASSERT_EQ(back.skeleton.joint_count(), target.skeleton.joint_count());
    for (int j = 0; j < target.skeleton.joint_count(); ++j)
      EXPECT_EQ(back.skeleton.joint(j).channels, target.skeleton.joint(j).channels) << target.skeleton.joint(j).name;
    // The root relative to the hips: within 5 cm (both files in cm) of where the target's frames put it.
    const int hips = *map_humanoid(target.skeleton).joint_of("Hips");
    std::vector<Eigen::Vector3d> want;  // the target's own root - hips, frame by frame (its first 30 frames)
    for (int f = 0; f < 30; ++f) {
      const auto p = positions_of(target.skeleton, target.motion, f);
      want.push_back(p[0] - p[hips]);
    }
    double worst = 0;
    for (int f = 0; f < r.motion.frame_count; ++f) {
      const auto p = positions_of(back.skeleton, back.motion, f);
      const Eigen::Vector3d got = p[0] - p[hips];
      if (file == cc) {
        // On the floor under the hips: the hips' height below them, nothing across.
        worst = std::max(worst, (got - want[0]).norm());
      } else {
        // Still at the origin where every frame of the target holds it.
        worst = std::max(worst, (p[0] - positions_of(target.skeleton, target.motion, 0)[0]).norm());
      }
    }
    std::printf("%s: root at most %.3f cm from the target's convention\n", file.filename().string().c_str(), worst);
    EXPECT_LT(worst, 5.0);
  }
}

// One contact rule (foot_contact.hpp): the runs the solver plants are the runs `score` finds on the source.
TEST(Retarget, ThePlantedRunsAreTheScoringRulesRuns) {
  const MotionFile src = walk();
  MotionFile target;
  target.skeleton = scale_skeleton(src.skeleton, map_humanoid(src.skeleton), parse_scale_spec("all=1.2"));
  RetargetOptions o;
  o.method = RetargetMethod::copy;
  const RetargetResult r = retarget(src, target, o);
  const MeasuredMotion m = measure_motion(src);
  const Contacts c = detect_contacts(m);
  ASSERT_EQ(r.summary.contacts.size(), c.joints.size());
  int runs = 0;
  for (std::size_t k = 0; k < c.joints.size(); ++k) {
    SCOPED_TRACE(c.joints[k].joint);
    const auto* s = &r.summary.contacts[0];
    for (const auto& x : r.summary.contacts)
      if (x.joint == c.joints[k].joint) s = &x;
    ASSERT_EQ(s->joint, c.joints[k].joint);
    std::vector<std::pair<int, int>> want;
    for (const auto& [a, b] : contact_runs(c.joints[k].contact, m.frame_time)) want.emplace_back(a, b + 1);
    EXPECT_EQ(s->intervals, want);
    runs += static_cast<int>(want.size());
  }
  EXPECT_GE(runs, 4);
}

// Frames that stop at the iteration cap are counted (the CLI reports them on standard error).
TEST(Retarget, FramesWithoutConvergenceAreCounted) {
  const MotionFile src = walk();
  MotionFile target;
  target.skeleton = scale_skeleton(src.skeleton, map_humanoid(src.skeleton), parse_scale_spec("thigh=1.4,shin=0.8"));
  RetargetOptions o;
  o.method = RetargetMethod::ik;
  o.frames = {1, 21, 1};
  o.max_iterations = 1;
  const RetargetResult r = retarget(src, target, o);
  const auto it = r.summary.terminations.find("NO_CONVERGENCE");
  ASSERT_NE(it, r.summary.terminations.end());
  EXPECT_GT(it->second, 0);
  EXPECT_EQ(r.summary.unconverged_frames, it->second);
  EXPECT_EQ(r.summary.max_iterations, 1);
  o.max_iterations = 50;
  EXPECT_EQ(retarget(src, target, o).summary.unconverged_frames, 0);
}

// A value beyond any physical range in a source built in memory is an error naming frame and channel.
TEST(Retarget, AbsurdSourceValuesAreLocatedErrors) {
  MotionFile bad = walk();
  bad.motion.values[static_cast<std::size_t>(7 * bad.motion.channel_count + 1)] = 1e300;
  try {
    retarget(bad, walk());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 7, joint Hips, Yposition (channel 1)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("physical range"), std::string::npos) << e.what();
  }
}

// A root joint far from the body (Bandai Namco's joint_Root: its Hips OFFSET is 4.5 m) is not the body:
// extents, up axes and floors come from the first joint with more than one child.
TEST(Retarget, TheBodyStartsBelowAFarRoot) {
  const MotionFile fixture = read_bvh(testing_data::synthetic_file("bandai_02_01.bvh"));
  std::vector<Joint> joints = fixture.skeleton.joints();
  const double near = Skeleton(joints).rest_height();
  joints[1].offset = Eigen::Vector3d(0.847027, 93.984, -452.225);  // the dataset's Hips OFFSET
  const Skeleton far(joints);
  EXPECT_EQ(far.body_root(), 1);  // Hips
  EXPECT_FALSE(far.in_body(0));
  EXPECT_TRUE(far.in_body(far.joint_count() - 1));
  EXPECT_DOUBLE_EQ(far.rest_height(), near);  // was the 452 of the root's distance
  // Retargeted onto that rig, the figure stands up in a filmstrip (it lay along Z).
  MotionFile target = fixture;
  target.skeleton = far;
  RetargetOptions o;
  o.method = RetargetMethod::ik;
  o.frames = {1, 9, 1};
  const RetargetResult r = retarget(walk(), target, o);
  EXPECT_EQ(draw_filmstrip(r.skeleton, r.motion, {}).up_axis, 1);
  // A chain without a branch is all body.
  std::vector<Joint> chain(joints.begin(), joints.begin() + 1);
  EXPECT_EQ(Skeleton(chain).body_root(), 0);
}
