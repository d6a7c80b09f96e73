// A score as CSV columns and as JSON.
#include <cmath>
#include <nlohmann/json.hpp>

#include "vtmotion/metrics.hpp"

namespace vtmotion {

namespace {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string column_name(std::string s) {
  for (char& c : s)
    if (c == ' ' || c == '-') c = '_';
  return s;
}

nlohmann::json summary_json(const MotionSummary& m) {
  return {{"file", m.file},
          {"profile", m.profile},
          {"frames", m.frames},
          {"motion_frames", m.motion_frames},
          {"frame_time", m.frame_time},
          {"tpose_dropped", m.tpose_dropped},
          {"first_frame", m.first_frame},
          {"tpose_check", m.tpose_check},
          {"root_offset_added", m.root_offset_added},
          {"up_axis", m.up_axis},
          {"leg_length", m.leg_length},
          {"height", m.height}};
}

nlohmann::json plant_json(const PlantFigures& p) {
  return {{"runs", p.runs},
          {"drift_mean_L", num(p.drift_mean)},
          {"drift_max_L", num(p.drift_max)},
          {"contact_steps", p.contact_steps},
          {"sliding_mean_H_per_s", num(p.sliding_mean)},
          {"sliding_p95_H_per_s", num(p.sliding_p95)}};
}

}  // namespace

std::vector<std::pair<std::string, double>> score_columns(const ScoreResult& r) {
  std::vector<std::pair<std::string, double>> c;
  c.emplace_back("time_offset_s", r.time_offset);
  c.emplace_back("heading_deg", r.heading_deg);
  c.emplace_back("heading_error_deg", r.heading_error_deg);
  c.emplace_back("compared_frames", r.compared_frames);
  c.emplace_back("contact_share_left", r.contact_share[0]);
  c.emplace_back("contact_share_right", r.contact_share[1]);
  c.emplace_back("drift_mean_L", r.output_plant.drift_mean);
  c.emplace_back("drift_max_L", r.output_plant.drift_max);
  c.emplace_back("sliding_mean_H_per_s", r.output_plant.sliding_mean);
  c.emplace_back("sliding_p95_H_per_s", r.output_plant.sliding_p95);
  c.emplace_back("source_drift_mean_L", r.source_plant.drift_mean);
  c.emplace_back("source_drift_max_L", r.source_plant.drift_max);
  c.emplace_back("source_sliding_mean_H_per_s", r.source_plant.sliding_mean);
  c.emplace_back("source_sliding_p95_H_per_s", r.source_plant.sliding_p95);
  c.emplace_back("contact_runs", r.output_plant.runs);
  c.emplace_back("penetration_mean_H", r.penetration_mean);
  c.emplace_back("penetration_max_H", r.penetration_max);
  c.emplace_back("floor_offset_H", r.floor_offset);
  c.emplace_back("floor_offset_sole_H", r.floor_offset_sole);
  c.emplace_back("hands_error_mean_H", r.hands_error_mean);
  c.emplace_back("hands_error_max_H", r.hands_error_max);
  c.emplace_back("head_error_mean_H", r.head_error_mean);
  c.emplace_back("head_error_max_H", r.head_error_max);
  c.emplace_back("bone_length_error_H", r.bone_length_error);
  for (const auto& p : r.pose) {
    c.emplace_back("pose_" + column_name(p.group) + "_mean_deg", p.mean_deg);
    c.emplace_back("pose_" + column_name(p.group) + "_p95_deg", p.p95_deg);
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string prefix = i == 0 ? "model" : "model2";
    const OutsideFigures* o = i < r.outside.size() ? &r.outside[i] : nullptr;
    c.emplace_back(prefix + "_output_outside_share", o ? o->output_share : kNotMeasured);
    c.emplace_back(prefix + "_source_outside_share", o ? o->source_share : kNotMeasured);
    c.emplace_back(prefix + "_newly_outside_share", o ? o->newly_outside_share : kNotMeasured);
  }
  c.emplace_back("jerk_output_H_per_s3", r.jerk_output);
  c.emplace_back("jerk_source_H_per_s3", r.jerk_source);
  c.emplace_back("jerk_ratio", r.jerk_ratio);
  return c;
}

std::string score_json(const ScoreResult& r, int indent) {
  nlohmann::json j;
  j["source"] = summary_json(r.source);
  j["output"] = summary_json(r.output);
  j["time_offset_s"] = r.time_offset;
  j["time_offset_searched"] = r.time_offset_searched;
  j["heading_deg"] = r.heading_deg;
  j["heading_error_deg"] = num(r.heading_error_deg);
  j["first_output_frame"] = r.first_output_frame;
  j["compared_frames"] = r.compared_frames;
  j["contacts"] = {{"left_share", r.contact_share[0]}, {"right_share", r.contact_share[1]}, {"source_floor", num(r.source_floor)}};
  j["output_plant"] = plant_json(r.output_plant);
  j["source_plant"] = plant_json(r.source_plant);
  j["floor"] = {{"output_floor", num(r.output_floor)},
                {"penetration_mean_H", num(r.penetration_mean)},
                {"penetration_max_H", num(r.penetration_max)},
                {"offset_H", num(r.floor_offset)},
                {"offset_sole_H", num(r.floor_offset_sole)}};
  j["end_effectors"] = {{"hands_mean_H", num(r.hands_error_mean)},
                        {"hands_max_H", num(r.hands_error_max)},
                        {"head_mean_H", num(r.head_error_mean)},
                        {"head_max_H", num(r.head_error_max)}};
  j["bone_length_error_H"] = num(r.bone_length_error);
  j["bone_length_worst_joint"] = r.bone_length_worst_joint;
  auto& pose = j["pose_fidelity"] = nlohmann::json::array();
  for (const auto& p : r.pose)
    pose.push_back({{"group", p.group}, {"samples", p.samples}, {"mean_deg", num(p.mean_deg)}, {"p95_deg", num(p.p95_deg)}});
  auto& outside = j["outside"] = nlohmann::json::array();
  for (const auto& o : r.outside) {
    nlohmann::json joints = nlohmann::json::array();
    for (std::size_t q = 0; q < o.joint_names.size(); ++q)
      joints.push_back({{"joint", o.joint_names[q]},
                        {"output_share", num(o.joint_output_share[q])},
                        {"source_share", num(o.joint_source_share[q])},
                        {"newly_outside_share", num(o.joint_newly_outside_share[q])}});
    outside.push_back({{"model", o.model},
                       {"joints_checked", o.joints},
                       {"joint_frames", o.joint_frames},
                       {"output_share", num(o.output_share)},
                       {"source_share", num(o.source_share)},
                       {"newly_outside_share", num(o.newly_outside_share)},
                       {"per_joint", std::move(joints)}});
  }
  j["jerk"] = {{"output_H_per_s3", num(r.jerk_output)}, {"source_H_per_s3", num(r.jerk_source)}, {"ratio", num(r.jerk_ratio)}};
  j["notes"] = r.notes;
  j["warnings"] = r.warnings;
  return j.dump(indent);
}

}  // namespace vtmotion
