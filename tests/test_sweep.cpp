// The paper's Section V sweep (sweep.hpp, vtmotion sweep): measured angles on the written BVH, the other
// joints kept, check's labels, other rigs, refusals, and the numbered points of the heat map and filmstrip.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_run.hpp"
#include "test_data.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/filmstrip.hpp"
#include "vtmotion/heatmap.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/sweep.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace fs = std::filesystem;
using namespace vtmotion;

namespace {

// The paper's Section V, in the paper's Table I frames (the README's sweep runs with --table paper).
const fs::path kShippedModel = fs::path(VTMOTION_SOURCE_DIR) / "constraints" / "paper-model.json";

const RegionModel& shipped() {
  static const RegionModel m = read_region_model(kShippedModel);
  return m;
}

// The shipped model with its calibration dropped: measured angles are then the raw Table I angles.
const RegionModel& shipped_raw() {
  static const RegionModel m = [] {
    RegionModel r = read_region_model(kShippedModel);
    r.calibration.clear();
    return r;
  }();
  return m;
}

// A standing CMU frame (subject 02, the start of 02_04 "jump, balance": frame 1, after the T-pose).
MotionFile cmu_standing() { return read_bvh(testing_data::data_file("cmu-mb/02_04.bvh")); }

// The README figure: RightForeArm from the posture's own angles to (80, 120) in 6 steps.
SweepRequest readme_request() {
  SweepRequest r;
  r.joint = "RightForeArm";
  r.frame = 1;
  r.to = std::array<double, 2>{80.0, 120.0};
  r.steps = 6;
  return r;
}

double omega_gap(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

// Raw (zeta, omega) of `joint` with references r1, r2, r3 in every frame of a BVH text, by forward
// kinematics and the angle formula: independent of the sweep's own measuring code.
std::vector<std::array<double, 2>> raw_angles(const std::string& bvh, const std::string& joint, const std::string& r1,
                                              const std::string& r2, const std::string& r3) {
  const MotionFile m = parse_bvh(bvh, "written.bvh");
  const int v = *m.skeleton.find(joint), a = *m.skeleton.find(r1), b = *m.skeleton.find(r2), c = *m.skeleton.find(r3);
  std::vector<std::array<double, 2>> out;
  KinematicsWorkspace<double> ws;
  for (int f = 0; f < m.motion.frame_count; ++f) {
    forward_kinematics(m.skeleton, m.motion.frame(f).data(), ws);
    double z = 0, w = 0;
    vector_torsion_checked(ws.world_position[c], ws.world_position[b], ws.world_position[a], ws.world_position[v], z, w);
    out.push_back({z, w});
  }
  return out;
}

// check's outside frames of one joint on a written BVH text (all frames listed).
std::set<int> check_outside_frames(const std::string& bvh, const std::string& joint) {
  const MotionFile w = parse_bvh(bvh, "written.bvh");
  CheckOptions o;
  o.worst = w.motion.frame_count;
  const CheckResult r = check_motion(w, shipped(), o);
  std::set<int> out;
  for (const auto& jc : r.joints)
    if (jc.joint == joint)
      for (const auto& f : jc.worst) out.insert(f.frame);
  return out;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

}  // namespace

TEST(Sweep, RawAnglesOnTheWrittenFileAreTheRequestedOnes) {
  // With a model of raw angles, the written BVH's forward kinematics gives exactly the requested pairs.
  const MotionFile m = cmu_standing();
  SweepRequest req = readme_request();
  req.from = std::array<double, 2>{30.0, 10.0};
  req.to = std::array<double, 2>{150.0, 350.0};
  req.steps = 9;
  const SweepResult r = sweep_joint(m, shipped_raw(), req);
  ASSERT_EQ(r.steps.size(), 9u);
  EXPECT_EQ(r.turned_joint, "RightArm");
  EXPECT_EQ(r.first_step_frame, 0);
  EXPECT_NE(r.convention.find("raw"), std::string::npos) << r.convention;
  const auto raw = raw_angles(r.bvh, "RightForeArm", "RightArm", "Spine1", "Spine");
  ASSERT_EQ(raw.size(), 9u);
  for (int s = 0; s < 9; ++s) {
    const double z = 30.0 + 15.0 * s, w = 10.0 + 42.5 * s;
    EXPECT_NEAR(r.steps[s].requested_zeta, z, 1e-12);
    EXPECT_NEAR(r.steps[s].requested_omega, w, 1e-12);
    EXPECT_NEAR(raw[s][0], z, 1e-6) << "step " << s + 1;
    EXPECT_LT(omega_gap(raw[s][1], w), 1e-6) << "step " << s + 1;
    EXPECT_NEAR(r.steps[s].measured_zeta, raw[s][0], 1e-9);
    EXPECT_LT(r.steps[s].error_deg, 1e-6);
  }
  // The single-posture files hold the same postures.
  for (int s = 0; s < 9; ++s) {
    const auto one = raw_angles(r.step_bvh[s], "RightForeArm", "RightArm", "Spine1", "Spine");
    ASSERT_EQ(one.size(), 1u);
    EXPECT_NEAR(one[0][0], raw[s][0], 1e-9);
  }
}

TEST(Sweep, ReadmeFigureMeasuredLabelledAndOtherJointsKept) {
  const MotionFile m = cmu_standing();
  const SweepResult r = sweep_joint(m, shipped(), readme_request());
  ASSERT_EQ(r.steps.size(), 6u);
  EXPECT_EQ(r.joint, "RightForeArm");
  EXPECT_EQ(r.rig_joint, "RightForeArm");
  EXPECT_EQ(r.turned_joint, "RightArm");
  EXPECT_EQ(r.refs, (std::array<std::string, 3>{"RightArm", "Spine1", "Spine"}));
  EXPECT_EQ(r.profile, "cmu-mb");
  EXPECT_TRUE(r.has_region);
  EXPECT_EQ(r.placement_passes, 1);
  EXPECT_EQ(r.calibration, "rest pose, 12 of 18 joints");
  // The posture's own angles (the warm area of the heat map, as the paper's initial posture) start the line.
  EXPECT_NEAR(r.pose_zeta, 81.276, 1e-3);
  EXPECT_NEAR(r.pose_omega, 355.674, 1e-3);
  EXPECT_EQ(r.pose_label, SweepLabel::inside);
  EXPECT_DOUBLE_EQ(r.steps[0].requested_zeta, r.pose_zeta);
  EXPECT_DOUBLE_EQ(r.steps[5].requested_omega, 120.0);
  for (const auto& st : r.steps) {
    EXPECT_NEAR(st.measured_zeta, st.requested_zeta, 1e-6);
    EXPECT_LT(omega_gap(st.measured_omega, st.requested_omega), 1e-6);
  }
  // The paper's pattern: natural, near the border, two outside, near the border again, natural.
  const std::vector<SweepLabel> expected = {SweepLabel::inside,  SweepLabel::inside, SweepLabel::outside,
                                            SweepLabel::outside, SweepLabel::inside, SweepLabel::inside};
  for (int s = 0; s < 6; ++s) EXPECT_EQ(r.steps[s].label, expected[s]) << "step " << s + 1;
  EXPECT_GT(r.steps[2].distance_outside_deg, 0.0);
  // Steps 2 and 5, "very close to one border" in the paper, lie in the tolerance band around the region's
  // core (inside the widened region only); 1 and 6 in the core. Negative signed distance = inside.
  for (int s : {0, 5}) EXPECT_TRUE(r.steps[s].in_core) << "step " << s + 1;
  for (int s : {1, 4}) EXPECT_FALSE(r.steps[s].in_core) << "step " << s + 1;
  for (int s : {0, 1, 4, 5}) EXPECT_LT(r.steps[s].signed_distance_deg, 0.0) << "step " << s + 1;
  for (int s : {2, 3}) EXPECT_DOUBLE_EQ(r.steps[s].signed_distance_deg, r.steps[s].distance_outside_deg);
  // ... and exactly check's decision on the written file (frames 2 and 3 outside), on check's own angles.
  EXPECT_EQ(check_outside_frames(r.bvh, "RightForeArm"), (std::set<int>{2, 3}));
  {
    CheckOptions o;
    o.keep_trajectories = true;
    const CheckResult c = check_motion(parse_bvh(r.bvh, "written.bvh"), shipped(), o);
    const auto jc = std::find_if(c.joints.begin(), c.joints.end(), [](const JointCheck& j) { return j.joint == "RightForeArm"; });
    ASSERT_NE(jc, c.joints.end());
    ASSERT_EQ(jc->trajectory.size(), 6u);
    for (int s = 0; s < 6; ++s) {
      EXPECT_NEAR(jc->trajectory[s][0], r.steps[s].measured_zeta, 1e-12);
      EXPECT_NEAR(jc->trajectory[s][1], r.steps[s].measured_omega, 1e-12);
    }
  }

  // Every channel but RightArm's three rotations is the input frame's, in every step.
  const MotionFile w = parse_bvh(r.bvh, "written.bvh");
  ASSERT_EQ(w.motion.frame_count, 6);
  ASSERT_EQ(w.skeleton.channel_count(), m.skeleton.channel_count());
  const int arm = *m.skeleton.find("RightArm");
  std::set<int> turned;
  for (int k = 0; k < 3; ++k) turned.insert(m.skeleton.layout(arm).rotation_channel[k]);
  int changed = 0;
  for (int s = 0; s < 6; ++s)
    for (int c = 0; c < m.skeleton.channel_count(); ++c) {
      if (turned.count(c)) {
        changed += w.motion.frame(s)[c] != m.motion.frame(1)[c];
        continue;
      }
      ASSERT_EQ(w.motion.frame(s)[c], m.motion.frame(1)[c]) << "step " << s + 1 << " channel " << c;
    }
  EXPECT_GE(changed, 10);  // steps 2-6 turn the arm (step 1 is the posture itself, up to rounding)
  // Step 1 is the input posture: RightArm's channels within 1e-9 degrees of the input's.
  for (int c : turned) EXPECT_NEAR(w.motion.frame(0)[c], m.motion.frame(1)[c], 1e-9);

  // Angles of every analysed joint whose quadruple does not move are unchanged; RightHand's move.
  const HumanoidMapping mapping = map_humanoid(m.skeleton);
  const std::vector<ReferenceJoints> refs = analysed_joints(m.skeleton, mapping, ReferenceTable::paper);
  const MotionAngles before = motion_angles(m.skeleton, m.motion, refs, FrameRange{1, 2, 1});
  const MotionAngles after = motion_angles(w.skeleton, w.motion, refs);
  const std::vector<std::string> labels = joint_labels(m.skeleton, &mapping);
  EXPECT_NE(std::find(r.moved_joints.begin(), r.moved_joints.end(), "RightHand"), r.moved_joints.end());
  int kept = 0;
  for (std::size_t k = 0; k < refs.size(); ++k) {
    const std::string& name = labels[refs[k].joint];
    if (name == "RightForeArm" ||
        std::find(r.moved_joints.begin(), r.moved_joints.end(), name) != r.moved_joints.end())
      continue;
    ++kept;
    for (int s = 0; s < 6; ++s) {
      EXPECT_NEAR(after.zeta(s, static_cast<int>(k)), before.zeta(0, static_cast<int>(k)), 1e-9) << name;
      EXPECT_LT(omega_gap(after.omega(s, static_cast<int>(k)), before.omega(0, static_cast<int>(k))), 1e-9) << name;
    }
  }
  EXPECT_GE(kept, 17);  // the other 17 paper joints at least
  for (const char* other : {"LeftForeArm", "RightArm", "Head", "LeftLeg"})
    EXPECT_EQ(std::find(r.moved_joints.begin(), r.moved_joints.end(), other), r.moved_joints.end()) << other;

  // The pictures: six numbered points (four filled inside, two open outside), six labelled columns.
  EXPECT_EQ(count(r.heatmap_svg, "class=\"marker inside\""), 4u);
  EXPECT_EQ(count(r.heatmap_svg, "class=\"marker outside\""), 2u);
  EXPECT_EQ(count(r.heatmap_svg, "class=\"marker-label\""), 6u);
  EXPECT_EQ(count(r.filmstrip_svg, "class=\"figure\""), 12u);  // 6 postures x front and side
  EXPECT_NE(r.filmstrip_svg.find(">3: outside<"), std::string::npos);
  EXPECT_NE(r.filmstrip_svg.find(">1: inside<"), std::string::npos);
  EXPECT_LT(r.heatmap_svg.size(), 1u << 20);
  EXPECT_LT(r.filmstrip_svg.size(), 1u << 20);
}

TEST(Sweep, OtherRigsMeasureAsCheckDoes) {
  // Four other rigs' conventions (names, rest poses, local axes, units, rotation orders) of the 02_01
  // walk: the requested model-convention angles are what the written file measures, and the labels are
  // check's. Bandai Namco's rest pose (bones along X) is not a posture: its files start with frame 0.
  struct Case {
    const char* file;
    const char* joint;
    const char* rig_joint;
    int first_step_frame;
  };
  for (const Case& c : {Case{"ccbase_02_01.bvh", "RightForeArm", "CC_Base_R_Forearm", 0},
                        Case{"bandai_02_01.bvh", "RightForeArm", "LowerArm_R", 1},
                        Case{"bandai_02_01.bvh", "LeftUpLeg", "UpperLeg_L", 1},
                        Case{"mixamo_02_01.bvh", "RightForeArm", "mixamorig:RightForeArm", 0},
                        Case{"daz_02_01.bvh", "LeftLeg", "lShin", 0}}) {
    SCOPED_TRACE(std::string(c.file) + " " + c.joint);
    const MotionFile m = read_bvh(testing_data::synthetic_file(c.file));
    SweepRequest req;
    req.joint = c.joint;
    req.frame = 40;
    req.from = std::array<double, 2>{60.0, 20.0};
    req.to = std::array<double, 2>{130.0, 300.0};
    req.steps = 5;
    const SweepResult r = sweep_joint(m, shipped(), req);
    EXPECT_EQ(r.rig_joint, c.rig_joint);
    EXPECT_EQ(r.first_step_frame, c.first_step_frame);
    EXPECT_TRUE(r.calibration_agrees);
    ASSERT_EQ(r.steps.size(), 5u);
    const std::set<int> outside = check_outside_frames(r.bvh, c.joint);
    for (int s = 0; s < 5; ++s) {
      const SweepStep& st = r.steps[s];
      EXPECT_NEAR(st.measured_zeta, st.requested_zeta, 1e-6) << "step " << s + 1;
      EXPECT_LT(omega_gap(st.measured_omega, st.requested_omega), 1e-6) << "step " << s + 1;
      EXPECT_EQ(st.label == SweepLabel::outside, outside.count(s + c.first_step_frame) == 1) << "step " << s + 1;
    }
    const MotionFile w = parse_bvh(r.bvh, "w.bvh");
    ASSERT_EQ(w.motion.frame_count, 5 + c.first_step_frame);
    if (c.first_step_frame) {
      // Frame 0 of the written file is the input's frame 0 (positions through the written skeleton).
      const auto a = world_positions(m.skeleton, m.motion, FrameRange{0, 1, 1});
      const auto b = world_positions(w.skeleton, w.motion, FrameRange{0, 1, 1});
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t j = 0; j < a.size(); ++j) EXPECT_LT((a[j] - b[j]).norm(), 1e-9);
    }
  }
}

TEST(Sweep, CanonicalNamesFirstThenTheFilesOwn) {
  const MotionFile m = cmu_standing();
  const HumanoidMapping mapping = map_humanoid(m.skeleton);
  // On CMU files the paper's Neck is the file's Neck1 (the file's Neck has zero length).
  EXPECT_EQ(find_sweep_joint(m.skeleton, mapping, "Neck"), m.skeleton.find("Neck1"));
  EXPECT_EQ(find_sweep_joint(m.skeleton, mapping, "rightforearm"), m.skeleton.find("RightForeArm"));
  EXPECT_EQ(find_sweep_joint(m.skeleton, mapping, "LThumb"), m.skeleton.find("LThumb"));
  EXPECT_FALSE(find_sweep_joint(m.skeleton, mapping, "Tail").has_value());
  const MotionFile cc = read_bvh(testing_data::synthetic_file("ccbase_02_01.bvh"));
  const HumanoidMapping cm = map_humanoid(cc.skeleton);
  EXPECT_EQ(find_sweep_joint(cc.skeleton, cm, "RightForeArm"), cc.skeleton.find("CC_Base_R_Forearm"));
  EXPECT_EQ(find_sweep_joint(cc.skeleton, cm, "CC_Base_R_Forearm"), cc.skeleton.find("CC_Base_R_Forearm"));
}

TEST(Sweep, RefusalsSayWhy) {
  const MotionFile m = cmu_standing();
  auto refused = [&](SweepRequest req, const std::string& words, bool usage) {
    try {
      sweep_joint(m, shipped(), req);
      ADD_FAILURE() << "not refused: " << words;
    } catch (const SweepRequestError& e) {
      EXPECT_TRUE(usage) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    } catch (const Error& e) {
      EXPECT_FALSE(usage) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  SweepRequest r = readme_request();
  r.joint = "Tail";
  refused(r, "no joint 'Tail'", true);
  r.joint = "LHipJoint";  // zero length
  refused(r, "not an analysed joint", true);
  r = readme_request();
  r.frame = 484;
  refused(r, "frame 484 is out of range", true);
  r = readme_request();
  r.to = std::array<double, 2>{181.0, 0.0};
  refused(r, "zeta must be between 0 and 180", true);
  r.to = std::array<double, 2>{90.0, -0.5};
  refused(r, "omega must be between 0 and 360", true);
  r.to = std::array<double, 2>{90.0, std::nan("")};
  refused(r, "omega must be between 0 and 360", true);
  r = readme_request();
  r.steps = 1;
  refused(r, "steps must be between 2", true);

  // A model whose RightForeArm references include a joint that turns with RightArm: not sweepable. (A
  // profile override cannot do this any more: a model joint is measured with the model's own references.)
  RegionModel odd = shipped();
  for (auto& h : odd.joints)
    if (h.joint == "RightForeArm") h.refs = {"RightArm", "RightHand", "Spine"};
  r = readme_request();
  try {
    sweep_joint(m, odd, r);
    ADD_FAILURE() << "not refused: a reference that turns with the parent";
  } catch (const SweepRequestError& e) {
    EXPECT_NE(std::string(e.what()).find("its reference RightHand turns with RightArm"), std::string::npos) << e.what();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("its reference RightHand turns with RightArm"), std::string::npos) << e.what();
  }
}

TEST(SweepDrawing, HeatmapMarkersAndFilmstripColumnLabels) {
  HeatmapInput in;
  in.joint = "J";
  in.bin_deg = 10;
  in.zeta_bins = 18;
  in.omega_bins = 36;
  in.counts.assign(18 * 36, 0);
  in.counts[9 * 36 + 3] = 5;
  in.markers = {{90, 30, "1", true}, {100, 350, "2", false}, {110, 10, "3", true}, {std::nan(""), 5, "4", true}};
  // Straight lines between the points as given (a sweep's line does not wrap): (90, 30) is at
  // x = 58 + 2 * 90 = 238, y = 52 + (360 - 30) = 382; (100, 350) at (258, 62); (110, 10) at (278, 402).
  in.markers_label = "steps";
  const Heatmap h = draw_heatmap(in);
  EXPECT_EQ(h.markers_drawn, 3);
  EXPECT_EQ(count(h.svg, "class=\"marker inside\""), 2u);
  EXPECT_EQ(count(h.svg, "class=\"marker outside\""), 1u);
  EXPECT_NE(h.svg.find(">2</text>"), std::string::npos);
  EXPECT_EQ(h.svg.find(">4</text>"), std::string::npos);
  const auto line = h.svg.find("class=\"marker-line\"");
  ASSERT_NE(line, std::string::npos);
  const auto d0 = h.svg.rfind("d=\"", line);
  const std::string d = h.svg.substr(d0 + 3, h.svg.find('"', d0 + 3) - d0 - 3);
  EXPECT_EQ(d, "M238 382L258 62L278 402");
  EXPECT_NE(h.svg.find("steps (filled = inside, open = outside)"), std::string::npos);

  // Filmstrip: column labels replace "frame N"; '!' draws the line in red.
  std::vector<Joint> joints(2);
  joints[0].name = "root";
  joints[0].channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
  joints[1].name = "tip";
  joints[1].parent = 0;
  joints[1].offset = Eigen::Vector3d(0, 2, 0);
  const Skeleton sk(joints);
  Motion mo;
  mo.channel_count = 3;
  mo.frame_count = 2;
  mo.values = {0, 0, 0, 1, 0, 0};
  FilmstripOptions fo;
  fo.frames = {0, 1};
  fo.views = {FilmstripView::Front};
  fo.column_labels = {{"1: inside", "a"}, {"!2: outside", "b"}};
  const Filmstrip f = draw_filmstrip(sk, mo, fo);
  EXPECT_NE(f.svg.find(">1: inside<"), std::string::npos);
  EXPECT_NE(f.svg.find("style=\"fill:#d62728;font-weight:bold\">2: outside<"), std::string::npos);
  EXPECT_EQ(f.svg.find("frame 0"), std::string::npos);
}

class SweepCli : public vtmotion::test::CliTest {};

TEST_F(SweepCli, WritesFilesAndASummaryThatCheckAgreesWith) {
  const fs::path in = testing_data::data_file("cmu-mb/02_04.bvh");
  const fs::path out = dir_ / "out";
  const auto r = run("sweep --pose " + q(in) + ":1 --joint RightForeArm --to 80,120 --steps 6 -o " + q(out) + " --table paper --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j, nlohmann::json::parse(read_text_file(out / "summary.json")));
  ASSERT_EQ(j["steps"].size(), 6u);
  for (const char* f : {"sweep.bvh", "pose.bvh", "filmstrip.svg", "heatmap.svg", "step-01.bvh", "step-06.bvh"}) {
    ASSERT_TRUE(fs::exists(out / f)) << f;
    EXPECT_LT(fs::file_size(out / f), 1u << 20) << f;
  }
  EXPECT_FALSE(fs::exists(out / "step-07.bvh"));
  // The measured angles, recomputed by the angles command from the written file, are the requested ones.
  const auto a = run("angles " + q(out / "sweep.bvh") + " --canonical --calibrated");
  ASSERT_EQ(a.status, 0) << a.err;
  std::map<int, std::array<double, 2>> forearm;
  std::istringstream csv(a.out);
  for (std::string line; std::getline(csv, line);) {
    std::istringstream ls(line);
    std::string frame, joint, z, w;
    std::getline(ls, frame, ',');
    std::getline(ls, joint, ',');
    std::getline(ls, z, ',');
    std::getline(ls, w, ',');
    if (joint == "RightForeArm") forearm[std::stoi(frame)] = {std::stod(z), std::stod(w)};
  }
  ASSERT_EQ(forearm.size(), 6u);
  for (int s = 0; s < 6; ++s) {
    const auto& st = j["steps"][s];
    EXPECT_NEAR(forearm[s][0], st["requested"]["zeta"].get<double>(), 1e-6);
    EXPECT_LT(omega_gap(forearm[s][1], st["requested"]["omega"].get<double>()), 1e-6);
    EXPECT_NEAR(forearm[s][0], st["measured"]["zeta"].get<double>(), 1e-9);
  }
  // The labels are check's, run on the written file.
  const auto c = run("check " + q(out / "sweep.bvh") + " --json --worst 100");
  ASSERT_EQ(c.status, 0) << c.err;
  std::set<int> outside;
  const nlohmann::json checked = nlohmann::json::parse(c.out);
  for (const auto& jc : checked["joints"])
    if (jc["joint"] == "RightForeArm")
      for (const auto& w : jc["worst"]) outside.insert(w["frame"].get<int>());
  for (int s = 0; s < 6; ++s) EXPECT_EQ(j["steps"][s]["label"] == "outside", outside.count(s) == 1) << "step " << s + 1;
  EXPECT_EQ(outside, (std::set<int>{2, 3}));
  // The table form names the convention and the steps.
  const auto t = run("sweep --pose " + q(in) + ":1 --joint RightForeArm --to 80,120 --table paper -o " + q(dir_ / "t"));
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("numbers: calibrated (rest-pose-1)"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("outside"), std::string::npos);
}

TEST_F(SweepCli, BadUsageExitsTwoWithoutOutput) {
  const fs::path in = testing_data::data_file("cmu-mb/02_04.bvh");
  const std::string base = "sweep --pose " + q(in) + ":1 -o " + q(dir_ / "out");
  for (const std::string& args :
       {base + " --joint Tail --to 80,120", base + " --joint LHipJoint --to 80,120", base + " --joint RightForeArm --to 200,10",
        base + " --joint RightForeArm --to 90,361", base + " --joint RightForeArm --to 90,-1", base + " --joint RightForeArm --to 90",
        base + " --joint RightForeArm --to a,b", base + " --joint RightForeArm --to 90,10x",
        base + " --joint RightForeArm --to 90,10 --from 1,2,3", base + " --joint RightForeArm --to 90,10 --steps 1",
        base + " --joint RightForeArm --to 90,10 --steps 2.5", base + " --joint RightForeArm",
        "sweep --pose " + q(in) + ":99999 -o " + q(dir_ / "out") + " --joint RightForeArm --to 90,10",
        "sweep --pose " + q(in) + ":x -o " + q(dir_ / "out") + " --joint RightForeArm --to 90,10"}) {
    const auto r = run(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("error: "), std::string::npos) << args;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << args;
  }
  // Unknown joint: a plain message naming it.
  EXPECT_NE(run(base + " --joint Tail --to 80,120").err.find("no joint 'Tail'"), std::string::npos);
  // A bad input file is exit 1 with file:line:column, and nothing is written.
  const fs::path bad = write("bad.bvh", "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 x\n}\n");
  const auto b = run("sweep --pose " + q(bad) + " -o " + q(dir_ / "out") + " --joint RightForeArm --to 90,10");
  EXPECT_EQ(b.status, 1);
  EXPECT_NE(b.err.find("bad.bvh:4:"), std::string::npos) << b.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  // The help says which convention the numbers use.
  const auto h = run("sweep --help");
  EXPECT_EQ(h.status, 0);
  EXPECT_NE(h.out.find("rest-pose-1"), std::string::npos);
  EXPECT_NE(h.out.find("the paper's raw angles"), std::string::npos);
}
