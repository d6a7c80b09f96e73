// vtmotion sweep --pose FILE[:FRAME] --joint JOINT --to ZETA,OMEGA [--from ZETA,OMEGA|pose] [--steps 6] -o DIR
// [--model MODEL]: the paper's Section V for one joint (sweep.hpp): the postures as BVH, a filmstrip
// (Fig. 4), the joint's heat map with the numbered points (Fig. 5) and a summary.
#include <fmt/format.h>

#include <charconv>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "cli/region_options.hpp"
#include "vtmotion/sweep.hpp"
#include "vtmotion/text.hpp"

namespace vtmotion::cli {
namespace {

struct SweepArgs {
  std::vector<std::string> pose;
  std::string joint;
  std::string from = "pose";
  std::string to;
  int steps = 6;
  std::string output;
  std::string model;
  std::string table;
  std::string profile;
  double mass = 0.995;
  double smoothing = 2.0;
  bool json = false;
};

// "ZETA,OMEGA" in degrees (zeta in [0, 180], omega in [0, 360]); "pose" (for --from) = nullopt.
std::optional<std::array<double, 2>> parse_angles(const std::string& text, const char* option, bool allow_pose) {
  if (allow_pose && text == "pose") return std::nullopt;
  const auto comma = text.find(',');
  std::array<double, 2> v{};
  bool ok = comma != std::string::npos;
  for (int k = 0; ok && k < 2; ++k) {
    const std::string part = k == 0 ? text.substr(0, comma) : text.substr(comma + 1);
    const char* b = part.data();
    const char* e = b + part.size();
    const auto r = std::from_chars(b, e, v[k]);
    ok = !part.empty() && r.ec == std::errc() && r.ptr == e && std::isfinite(v[k]);
  }
  if (!ok)
    throw UsageError(fmt::format("{}: '{}' is not ZETA,OMEGA (two numbers in degrees, for example 90,200{})", option, text,
                                 allow_pose ? ", or 'pose'" : ""));
  if (v[0] < 0.0 || v[0] > 180.0)
    throw UsageError(fmt::format("{}: zeta must be between 0 and 180 degrees, not {}", option, v[0]));
  if (v[1] < 0.0 || v[1] > 360.0)
    throw UsageError(fmt::format("{}: omega must be between 0 and 360 degrees, not {}", option, v[1]));
  return v;
}

// FILE[:FRAME]: a trailing ":digits" is the frame unless the whole text names an existing file.
std::pair<std::vector<std::string>, int> parse_pose(std::vector<std::string> pose) {
  std::string& last = pose.back();
  std::error_code ec;
  const auto colon = last.rfind(':');
  if (colon == std::string::npos || std::filesystem::exists(last, ec)) return {pose, 0};
  const std::string frame_text = last.substr(colon + 1);
  int frame = 0;
  const auto r = std::from_chars(frame_text.data(), frame_text.data() + frame_text.size(), frame);
  if (frame_text.empty() || r.ec != std::errc() || r.ptr != frame_text.data() + frame_text.size() || frame < 0)
    throw UsageError("--pose: '" + frame_text + "' is not a frame number (FILE:FRAME, frames counted from 0)");
  last.resize(colon);
  if (last.empty()) throw UsageError("--pose: no file before ':" + frame_text + "'");
  return {pose, frame};
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string fixed(double v, int decimals) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "undef"; }

int run_sweep(const SweepArgs& a) {
  const auto to = parse_angles(a.to, "--to", false);
  const auto from = parse_angles(a.from, "--from", true);
  const auto [inputs, frame] = parse_pose(a.pose);
  const std::filesystem::path dir(a.output);
  struct Output {
    std::string name;
    const std::string* content;
  };
  // Names first, so an output that is an input is refused before any work.
  std::vector<std::string> names = {"sweep.bvh", "pose.bvh", "filmstrip.svg", "heatmap.svg", "summary.json"};
  for (int s = 0; s < a.steps; ++s) names.push_back(fmt::format("step-{:02d}.bvh", s + 1));
  for (const auto& n : names) refuse_output_over_inputs((dir / n).string(), inputs);

  std::string model_path;
  const RegionModel model = load_model_or_default(a.model, &model_path, a.table);
  const MotionFile pose = load_motion(inputs);
  RigProfile storage;
  SweepRequest req;
  req.joint = utf8_from_bytes(a.joint);
  req.frame = frame;
  req.from = from;
  req.to = to;
  req.steps = a.steps;
  req.profile = resolve_profile(a.profile, storage);
  req.region.mass = a.mass;
  req.region.smoothing_deg = a.smoothing;
  SweepResult r;
  try {
    r = sweep_joint(pose, model, req);
  } catch (const SweepRequestError& e) {
    throw UsageError(e.what());
  }

  nlohmann::json j;
  j["file"] = pose.source;
  j["frame"] = r.frame;
  j["model"] = model_path;
  j["joint"] = r.joint;
  j["rig_joint"] = r.rig_joint;
  j["turned_joint"] = r.turned_joint;
  j["refs"] = r.refs;
  j["profile"] = r.profile;
  j["convention"] = r.convention;
  j["calibration"] = r.calibration;
  j["first_step_frame"] = r.first_step_frame;
  j["placement_passes"] = r.placement_passes;
  j["calibration_agrees"] = r.calibration_agrees;
  j["has_region"] = r.has_region;
  j["pose"] = {{"zeta", number_or_null(r.pose_zeta)}, {"omega", number_or_null(r.pose_omega)}, {"label", to_string(r.pose_label)}};
  j["from"] = {r.steps.front().requested_zeta, r.steps.front().requested_omega};
  j["to"] = {r.steps.back().requested_zeta, r.steps.back().requested_omega};
  auto& steps = j["steps"] = nlohmann::json::array();
  for (std::size_t s = 0; s < r.steps.size(); ++s) {
    const SweepStep& st = r.steps[s];
    steps.push_back({{"step", s + 1},
                     {"requested", {{"zeta", st.requested_zeta}, {"omega", st.requested_omega}}},
                     {"measured", {{"zeta", number_or_null(st.measured_zeta)}, {"omega", number_or_null(st.measured_omega)}}},
                     {"raw", {{"zeta", number_or_null(st.raw_zeta)}, {"omega", number_or_null(st.raw_omega)}}},
                     {"error_deg", number_or_null(st.error_deg)},
                     {"label", to_string(st.label)},
                     {"distance_outside_deg", number_or_null(st.distance_outside_deg)},
                     {"signed_distance_deg", number_or_null(st.signed_distance_deg)},
                     {"in_core", st.in_core},
                     {"other_joints_outside", st.other_joints_outside},
                     {"turned_joint_channels", st.turned_euler_deg},
                     {"file", fmt::format("step-{:02d}.bvh", s + 1)}});
  }
  j["moved_joints"] = r.moved_joints;
  j["files"] = {{"motion", "sweep.bvh"}, {"pose", "pose.bvh"}, {"filmstrip", "filmstrip.svg"}, {"heatmap", "heatmap.svg"}};
  const std::string summary = json_text(j) + "\n";

  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("cannot create folder " + dir.string() + ": " + ec.message());
  std::vector<Output> outputs = {{"sweep.bvh", &r.bvh},
                                 {"pose.bvh", &r.pose_bvh},
                                 {"filmstrip.svg", &r.filmstrip_svg},
                                 {"heatmap.svg", &r.heatmap_svg}};
  for (std::size_t s = 0; s < r.step_bvh.size(); ++s) outputs.push_back({names[5 + s], &r.step_bvh[s]});
  outputs.push_back({"summary.json", &summary});
  for (const auto& o : outputs) write_text_file_atomic(dir / o.name, *o.content);

  if (a.json) {
    std::cout << summary;
    return 0;
  }
  std::cout << fmt::format("{} ({} in the file; {} turns), references {}, {}, {}; profile {}\n", r.joint, r.rig_joint,
                           r.turned_joint, r.refs[0], r.refs[1], r.refs[2], r.profile.empty() ? "none" : r.profile);
  std::cout << "numbers: " << r.convention << "\n";
  std::cout << "check's calibration of the written file: " << r.calibration << "\n";
  std::cout << fmt::format("posture {} frame {}: zeta {}, omega {}, {}\n\n", pose.source, r.frame, fixed(r.pose_zeta, 3),
                           fixed(r.pose_omega, 3), to_string(r.pose_label));
  std::cout << fmt::format("{:>4}  {:^19}  {:^19}  {:>9}  {:<18}  {}\n", "", "requested", "measured on the BVH", "error",
                           "region (border", "");
  std::cout << fmt::format("{:>4}  {:>9} {:>9}  {:>9} {:>9}  {:>9}  {:<18}  {}\n", "step", "zeta", "omega", "zeta", "omega",
                           "(deg)", "distance, deg)", "other joints outside");
  for (std::size_t s = 0; s < r.steps.size(); ++s) {
    const SweepStep& st = r.steps[s];
    std::string others;
    for (const auto& o : st.other_joints_outside) others += (others.empty() ? "" : ", ") + o;
    std::string region = to_string(st.label);
    if (std::isfinite(st.signed_distance_deg))
      region += fmt::format(" ({:.1f}{})", std::abs(st.signed_distance_deg),
                            st.label == SweepLabel::inside && !st.in_core ? ", band" : "");
    std::cout << fmt::format("{:>4}  {:>9} {:>9}  {:>9} {:>9}  {:>9.2e}  {:<18}  {}\n", s + 1, fixed(st.requested_zeta, 3),
                             fixed(st.requested_omega, 3), fixed(st.measured_zeta, 3), fixed(st.measured_omega, 3),
                             st.error_deg, region, others.empty() ? "-" : others);
  }
  if (!r.calibration_agrees)
    std::cout << "\nwarning: the written file's calibration still changed after " << r.placement_passes << " placements\n";
  if (r.first_step_frame)
    std::cout << "\nthis rig's rest pose is not a standing posture, so check calibrates a file from its frame 0: every "
                 "BVH written starts with the input's frame 0, step 1 is frame 1\n";
  std::cout << fmt::format("\nwrote {}: sweep.bvh ({} frames{}), step-01.bvh to step-{:02d}.bvh, pose.bvh, "
                           "filmstrip.svg, heatmap.svg, summary.json\n",
                           dir.string(), r.steps.size() + r.first_step_frame,
                           r.first_step_frame ? ": the input's frame 0, then one per step" : ", one per step", r.steps.size());
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "The paper's Section V for one joint: move its (zeta, omega) along a straight line across its heat map in STEPS "
      "postures, every other joint's local rotation kept, and write into DIR: sweep.bvh (one frame per step; on rigs "
      "whose rest pose is not a standing posture, such as CC_Base and Bandai Namco, every BVH written starts with the "
      "input's frame 0, from which check calibrates such files), "
      "step-NN.bvh (one posture each), pose.bvh (the input posture), filmstrip.svg (the postures, front and side, the "
      "limb that turns in red: the paper's Fig. 4), heatmap.svg (the joint's heat map with the points numbered, filled "
      "inside the region and open outside: Fig. 5) and summary.json; a table goes to standard output. "
      "What turns: (zeta, omega) of joint v fix the direction from its first reference joint r1 to v, so v's parent "
      "turns (for RightForeArm, the elbow, the shoulder joint RightArm turns and the whole arm swings, bent as it was) "
      "by the smallest rotation that puts v in the new direction. "
      "The numbers are in the convention check and plot use for this rig: with the shipped model (calibrated, "
      "rest-pose-1) Table I's frames turned onto the CMU rig's by one constant rotation per rig and joint (none on CMU "
      "subject 02, so there they are the paper's raw angles); with a model learned with learn --raw, raw angles. "
      "Each point's 'measured' angles are recomputed from the written BVH, and its inside/outside label is check's "
      "decision on that file (same model, --mass and --smoothing). "
      "Exit codes: 0 done, 1 a bad input file or a joint that cannot be swept on this rig, 2 bad usage (unknown joint, "
      "values out of range, frame out of range).");
  auto a = std::make_shared<SweepArgs>();
  app.add_option("--pose", a->pose,
                 "the posture: FILE.bvh[:FRAME] or SKELETON.asf MOTION.amc[:FRAME] (frames from 0; default frame 0, which "
                 "in cgspeed CMU files is an added T-pose)")
      ->required()
      ->expected(1, 2);
  app.add_option("--joint", a->joint, "the joint to move: a canonical name (RightForeArm, LeftLeg, ...) or the file's own name")
      ->required();
  app.add_option("--from", a->from, "first point ZETA,OMEGA in degrees, or 'pose' for the posture's own angles (default)");
  app.add_option("--to", a->to, "last point ZETA,OMEGA in degrees (zeta 0-180, omega 0-360)")->required();
  app.add_option("--steps", a->steps, "postures along the line, both ends included (2-200)")
      ->default_val(6)
      ->check(number_in(2, kMaxSweepSteps));
  app.add_option("-o,--output", a->output, "output folder (created; its files are replaced)")->required();
  app.add_option("--model", a->model, "region model (default: the shipped model, see constraints/README.md; env VTMOTION_MODEL)");
  add_model_table_option(app, a->table);
  app.add_option("--profile", a->profile, "rig profile name or profile JSON file (default: the best built-in)");
  app.add_option("--mass", a->mass, "share of the smoothed mass a region keeps (as check)")->default_val(0.995)->check(number_in(1e-9, 1.0));
  app.add_option("--smoothing", a->smoothing, "Gaussian smoothing on the sphere, degrees (as check)")
      ->default_val(2.0)
      ->check(number_in(0.0, 45.0));
  app.add_flag("--json", a->json, "print summary.json instead of the table");
  run = [a] { return run_sweep(*a); };
}
Register reg("sweep", setup);

}  // namespace
}  // namespace vtmotion::cli
