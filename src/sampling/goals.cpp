// Constrained generation (sample_goals.hpp).
#include "vtmotion/sample_goals.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "vtmotion/error.hpp"
#include "vtmotion/kinematics.hpp"

namespace vtmotion {
namespace {

SourceLocation location_of(const std::string& text, std::size_t byte, const std::string& file) {
  int line = 1, column = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {file, line, column};
}

struct FootGoal {
  int toe = -1, ankle = -1;
  double ankle_height = 0;  // above the floor at the reference posture
};

struct PenaltyTerm {
  std::shared_ptr<const RegionDistanceField> field;
  RegionPenaltyOptions options;
  std::array<int, 4> joints;  // r3, r2, r1, v
};

struct GoalCost {
  const Skeleton* skeleton = nullptr;
  std::vector<double> base;
  std::vector<int> free;
  std::vector<std::pair<int, Eigen::Vector3d>> positions;  // joint, goal
  std::vector<double> position_weight;
  std::vector<FootGoal> feet;
  std::vector<double> foot_weight;
  std::vector<PenaltyTerm> penalties;
  Eigen::Vector3d up;
  double floor = 0, height = 1, goal_w = 1, feasibility_w = 1, prior_w = 1;
  int residual_count() const {
    return static_cast<int>(3 * positions.size() + 2 * feet.size() + penalties.size() + free.size());
  }

  template <typename T>
  bool operator()(T const* const* p, T* r) const {
    std::vector<T> channels(base.size());
    for (std::size_t i = 0; i < base.size(); ++i) channels[i] = T(base[i]);
    for (std::size_t i = 0; i < free.size(); ++i) channels[static_cast<std::size_t>(free[i])] = p[0][i];
    KinematicsWorkspace<T> ws;
    forward_kinematics(*skeleton, channels.data(), ws);
    int k = 0;
    for (std::size_t g = 0; g < positions.size(); ++g) {
      const Eigen::Matrix<T, 3, 1> d = ws.world_position[positions[g].first] - positions[g].second.cast<T>();
      for (int a = 0; a < 3; ++a) r[k++] = T(goal_w * position_weight[g] / height) * d[a];
    }
    const Eigen::Matrix<T, 3, 1> upt = up.cast<T>();
    for (std::size_t g = 0; g < feet.size(); ++g) {
      const T toe = ws.world_position[feet[g].toe].dot(upt) - T(floor);
      const T ankle = ws.world_position[feet[g].ankle].dot(upt) - T(floor + feet[g].ankle_height);
      r[k++] = T(goal_w * foot_weight[g] / height) * toe;
      r[k++] = T(goal_w * foot_weight[g] / height) * ankle;
    }
    for (const auto& t : penalties)
      r[k++] = T(feasibility_w) * region_penalty_residual(*t.field, t.options, ws.world_position[t.joints[0]],
                                                          ws.world_position[t.joints[1]], ws.world_position[t.joints[2]],
                                                          ws.world_position[t.joints[3]]);
    for (std::size_t i = 0; i < free.size(); ++i) r[k++] = T(prior_w) * (p[0][i] - T(base[static_cast<std::size_t>(free[i])]));
    return true;
  }
};

}  // namespace

std::vector<PostureGoal> parse_goals(const std::string& text, const std::string& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParseError(location_of(text, e.byte > 0 ? e.byte - 1 : 0, file), "not JSON: " + std::string(e.what()));
  }
  const SourceLocation top{file, 1, 1};
  if (!j.is_object() || !j.contains("goals") || !j["goals"].is_array())
    throw ParseError(top, "expected {\"goals\": [...]}");
  std::vector<PostureGoal> out;
  for (const auto& g : j["goals"]) {
    if (!g.is_object()) throw ParseError(top, "a goal is not an object");
    PostureGoal goal;
    for (const auto& [key, v] : g.items()) {
      if (key == "joint") {
        if (!v.is_string()) throw ParseError(top, "\"joint\" is not a string");
        goal.joint = v.get<std::string>();
        const auto& names = canonical_joint_names();
        if (std::find(names.begin(), names.end(), goal.joint) == names.end())
          throw ParseError(top, "\"" + goal.joint + "\" is not a canonical joint name (LeftHand, RightFoot, Head, ...)");
      } else if (key == "at") {
        if (!v.is_array() || v.size() != 3) throw ParseError(top, "\"at\" is not [x, y, z]");
        for (int a = 0; a < 3; ++a) {
          if (!v[a].is_number() || !std::isfinite(v[a].get<double>())) throw ParseError(top, "\"at\" holds a value that is not a finite number");
          goal.at[a] = v[a].get<double>();
        }
      } else if (key == "feet_on_floor") {
        if (!v.is_boolean()) throw ParseError(top, "\"feet_on_floor\" is not true or false");
        if (v.get<bool>()) goal.kind = PostureGoal::Kind::feet_on_floor;
      } else if (key == "weight") {
        if (!v.is_number() || !(v.get<double>() >= 0) || !std::isfinite(v.get<double>()))
          throw ParseError(top, "\"weight\" must be a finite number >= 0");
        goal.weight = v.get<double>();
      } else {
        throw ParseError(top, "unknown goal key \"" + key + "\" (joint, at, feet_on_floor, weight)");
      }
    }
    if (goal.kind == PostureGoal::Kind::position && (goal.joint.empty() || !g.contains("at")))
      throw ParseError(top, "a position goal needs \"joint\" and \"at\"");
    out.push_back(goal);
  }
  return out;
}

GoalSolveReport solve_posture_goals(const PostureSampler& s, const RegionPenaltyModel& fields,
                                    const std::vector<PostureGoal>& goals, double* channels, const GoalSolveOptions& o) {
  const Skeleton& sk = s.skeleton();
  const HumanoidMapping& map = s.mapping();
  auto cost = std::make_unique<GoalCost>();
  GoalCost& c = *cost;
  c.skeleton = &sk;
  c.base.assign(channels, channels + sk.channel_count());
  c.up = s.up();
  c.floor = s.floor_height();
  c.height = s.body_height();
  c.goal_w = o.goal_weight;
  c.feasibility_w = std::sqrt(o.feasibility_weight);
  c.prior_w = std::sqrt(o.prior_weight);
  // Free channels: rotations of mapped or zero-length joints with three rotation channels, the root's position.
  const auto zero = zero_length_joints(sk);
  for (int j = 0; j < sk.joint_count(); ++j) {
    const JointLayout& l = sk.layout(j);
    if (j == 0)
      for (int a = 0; a < 3; ++a)
        if (l.position_channel[a] >= 0) c.free.push_back(l.position_channel[a]);
    if (l.rotation_count == 3 && (!map.canonical_of_joint[static_cast<std::size_t>(j)].empty() || zero[j]))
      for (int k = 0; k < 3; ++k) c.free.push_back(l.rotation_channel[k]);
  }
  std::vector<std::string> names;
  const std::vector<Eigen::Vector3d>& ref = s.reference_positions();
  for (const auto& g : goals) {
    if (g.kind == PostureGoal::Kind::position) {
      const auto j = map.joint_of(g.joint);
      if (!j) throw Error("goal: the rig maps no joint to " + g.joint);
      c.positions.push_back({*j, g.at});
      c.position_weight.push_back(g.weight);
    } else {
      for (const char* side : {"Left", "Right"}) {
        const auto ankle = map.joint_of(std::string(side) + "Foot"), toe = map.joint_of(std::string(side) + "ToeBase");
        if (!ankle || !toe) throw Error(std::string("goal: the rig maps no ") + side + "Foot/" + side + "ToeBase");
        c.feet.push_back({*toe, *ankle, std::max(0.0, ref[*ankle].dot(c.up) - ref[*toe].dot(c.up))});
        c.foot_weight.push_back(g.weight);
      }
    }
  }
  for (std::size_t k = 0; k < s.joints().size(); ++k) {
    const auto field = fields.find(s.joints()[k].name);
    if (!field) continue;
    RegionPenaltyOptions po;
    po.margin_deg = -1.0;
    po = calibrated_penalty_options(s.calibration(), k, po);
    const auto& r = s.joints()[k].refs;
    c.penalties.push_back({field, po, {r.refs[2], r.refs[1], r.refs[0], r.joint}});
  }
  const std::vector<int> free_channels = c.free;
  std::vector<double> x(c.free.size());
  for (std::size_t i = 0; i < c.free.size(); ++i) x[i] = channels[c.free[i]];
  const int nres = c.residual_count();
  auto* fn = new ceres::DynamicAutoDiffCostFunction<GoalCost, 8>(cost.release());
  fn->AddParameterBlock(static_cast<int>(x.size()));
  fn->SetNumResiduals(nres);
  ceres::Problem problem;
  problem.AddResidualBlock(fn, nullptr, x.data());
  ceres::Solver::Options so;
  so.max_num_iterations = o.max_iterations;
  so.linear_solver_type = ceres::DENSE_QR;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  GoalSolveReport rep;
  // Write back (channels not free keep their values).
  for (std::size_t i = 0; i < free_channels.size(); ++i) channels[free_channels[i]] = x[i];
  rep.iterations = static_cast<int>(summary.iterations.size());
  rep.termination = ceres::TerminationTypeToString(summary.termination_type);
  // Residuals measured on the solved posture.
  KinematicsWorkspace<double> ws;
  forward_kinematics(sk, channels, ws);
  const double h = s.body_height();
  for (const auto& g : goals) {
    if (g.kind == PostureGoal::Kind::position) {
      const int j = *map.joint_of(g.joint);
      GoalResidual gr;
      gr.goal = fmt::format("{} at ({:g}, {:g}, {:g})", g.joint, g.at[0], g.at[1], g.at[2]);
      gr.residual = (ws.world_position[j] - g.at).norm();
      gr.residual_h = gr.residual / h;
      gr.met = gr.residual_h <= o.tolerance_h;
      rep.goals.push_back(gr);
    } else {
      for (const char* side : {"Left", "Right"}) {
        const int ankle = *map.joint_of(std::string(side) + "Foot"), toe = *map.joint_of(std::string(side) + "ToeBase");
        const double ah = std::max(0.0, ref[ankle].dot(s.up()) - ref[toe].dot(s.up()));
        GoalResidual gr;
        gr.goal = std::string(side) + " foot on the floor";
        const double dt = ws.world_position[toe].dot(s.up()) - s.floor_height();
        const double da = ws.world_position[ankle].dot(s.up()) - s.floor_height() - ah;
        gr.residual = std::sqrt(dt * dt + da * da);
        gr.residual_h = gr.residual / h;
        gr.met = gr.residual_h <= o.tolerance_h;
        rep.goals.push_back(gr);
      }
    }
  }
  rep.verdict = s.judge(channels);
  return rep;
}

}  // namespace vtmotion
