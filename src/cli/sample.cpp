// vtmotion sample --skeleton SKEL.bvh [--model M] --count N [--seed S] [--method uniform|box|vt] -o OUT.bvh
//   [--summary S.json]: random postures (or, with --motion, a random motion) for a skeleton.
#include <fmt/format.h>

#include <charconv>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "cli/region_options.hpp"
#include "vtmotion/filmstrip.hpp"
#include "vtmotion/gltf_writer.hpp"
#include "vtmotion/view_page.hpp"
#include "cli/view_options.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/metrics.hpp"
#include "vtmotion/sample_goals.hpp"
#include "vtmotion/sample_motion.hpp"
#include "vtmotion/sampling.hpp"

namespace vtmotion::cli {
namespace {

struct SampleArgs {
  std::vector<std::string> skeleton;
  std::string model, table, method = "vt", output, summary, keep, pose, filmstrip, profile, speeds, view;
  std::vector<std::string> train, speed_data;
  std::string write_speeds, goals, asf_limits;
  int count = 100;
  double power = 1.0;
  std::uint64_t seed = 1;
  int threads = 1;
  int max_attempts = 1000;
  bool no_floor = false, random_heading = false, no_reject = false, reject = false;
  bool motion = false;
  int frames = 300;
  double fps = 30.0;
};

// "FILE:FRAME" (the last ':' followed by digits), or FILE alone (frame 0).
std::pair<std::string, int> split_pose(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon != std::string::npos && colon + 1 < text.size() &&
      text.find_first_not_of("0123456789", colon + 1) == std::string::npos) {
    try {
      return {text.substr(0, colon), std::stoi(text.substr(colon + 1))};
    } catch (const std::exception&) {
      throw UsageError("--pose: frame number too large in '" + text + "'");
    }
  }
  return {text, 0};
}

nlohmann::json counts_json(const SampleCounts& c) {
  nlohmann::json j;
  j["postures"] = c.postures;
  j["attempts"] = c.attempts;
  j["accepted_at_first_attempt"] = c.accepted_first;
  j["redrawn"] = c.attempts - c.postures;
  j["never_passed"] = c.exhausted;
  j["redrawn_outside_by_joint"] = c.outside;
  j["redrawn_self_intersection_by_pair"] = c.self_intersection;
  j["degenerate"] = c.degenerate;
  return j;
}

int run_sample(const SampleArgs& a) {
  const auto method = parse_sample_method(a.method);
  if (!method) throw UsageError("--method: '" + a.method + "' is not uniform, box or vt");
  std::vector<std::string> inputs = a.skeleton;
  if (!a.model.empty()) inputs.push_back(a.model);
  for (const auto& t : a.train) inputs.push_back(t);
  if (!a.asf_limits.empty()) inputs.push_back(a.asf_limits);
  refuse_output_over_inputs(a.output, inputs);
  if (!a.summary.empty()) refuse_output_over_inputs(a.summary, inputs, "--summary");
  if (!a.filmstrip.empty()) refuse_output_over_inputs(a.filmstrip, inputs, "--filmstrip");
  if (!a.view.empty()) {
    refuse_output_over_inputs(a.view, inputs, "--view");
    resolve_three_dir("");  // fail before the work when three.js is missing
  }
  if (!a.keep.empty() && a.pose.empty()) throw UsageError("--keep needs --pose FILE:FRAME");
  if (a.motion && *method != SampleMethod::vt) throw UsageError("--motion needs --method vt");
  if (!a.goals.empty() && (a.motion || *method != SampleMethod::vt)) throw UsageError("--goals needs --method vt and postures (not --motion)");
  if (!a.speeds.empty() && !a.speed_data.empty()) throw UsageError("give --speeds or --speed-data, not both");
  if (!a.write_speeds.empty()) refuse_output_over_inputs(a.write_speeds, inputs, "--write-speeds");
  if (*method == SampleMethod::box && a.train.empty() && a.asf_limits.empty())
    throw UsageError("--method box needs --train FILES... (motions on the same rig: the channel ranges) or --asf-limits SKELETON.asf");
  if (!a.train.empty() && !a.asf_limits.empty()) throw UsageError("give --train or --asf-limits, not both");

  MotionFile skeleton = load_motion(a.skeleton);
  RigProfile storage;
  SampleOptions opt;
  opt.method = *method;
  opt.seed = a.seed;
  opt.density_power = a.power;
  opt.max_attempts = a.max_attempts;
  opt.feet_on_floor = !a.no_floor;
  opt.random_heading = a.random_heading;
  // vt redraws by default; the baselines are what rigs do (no region check) unless --reject.
  const bool reject = a.reject || (*method == SampleMethod::vt && !a.no_reject);
  opt.reject_outside = reject;
  opt.reject_self_intersection = reject;
  opt.profile = resolve_profile(a.profile, storage);
  std::string model_path;
  std::optional<RegionModel> model;
  if (*method == SampleMethod::vt || reject || !a.keep.empty()) model = load_model_or_default(a.model, &model_path, a.table);
  ChannelBox box;
  if (*method == SampleMethod::box && !a.asf_limits.empty()) {
    box = channel_box_from_asf(skeleton.skeleton, read_asf(a.asf_limits));
    opt.box = &box;
  } else if (*method == SampleMethod::box) {
    std::vector<MotionFile> files;
    for (const auto& in : collect_motion_inputs(a.train)) files.push_back(load_motion_input(in));
    std::vector<const MotionFile*> ptrs;
    for (const auto& f : files) ptrs.push_back(&f);
    box = channel_box_from_motions(skeleton.skeleton, ptrs);
    opt.box = &box;
  }
  MotionFile pose;
  if (!a.keep.empty()) {
    const auto [file, frame] = split_pose(a.pose);
    pose = load_motion({file});
    opt.keep = keep_group_joints(a.keep);
    opt.keep_pose = &pose;
    opt.keep_frame = frame;
  }
  const PostureSampler sampler(skeleton, model ? &*model : nullptr, opt);

  SampleCounts counts;
  Motion out;
  const int threads = a.threads > 0 ? a.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  nlohmann::json motion_summary;
  if (a.motion) {
    JointSpeeds speeds;
    if (!a.speeds.empty()) speeds = read_joint_speeds(a.speeds);
    else if (!a.speed_data.empty()) speeds = learn_joint_speeds(collect_motion_inputs(a.speed_data), *model);
    else speeds = read_default_joint_speeds();
    if (!a.write_speeds.empty()) write_output(a.write_speeds, joint_speeds_to_json(speeds) + "\n");
    Progress bar("sample motion", a.frames);
    MotionSampleOptions mo;
    mo.frames = a.frames;
    mo.fps = a.fps;
    MotionSampleReport report;
    out = sample_motion(sampler, speeds, mo, a.seed, report, [&](int done, int) { bar.update(done); });
    bar.finish();
    counts = report.counts;
    motion_summary = {{"fps", a.fps},
                      {"keys", report.keys},
                      {"keys_redrawn", report.keys_redrawn},
                      {"holds", report.holds},
                      {"frames_failing_checks", report.frames_failing},
                      {"max_speed_over_p999", report.max_speed_ratio},
                      {"max_speed_joint", report.max_speed_joint}};
    // Feet, measured on the written motion as `score` measures any motion (DOMAIN 6 contacts on itself).
    MotionFile written;
    written.skeleton = sampler.skeleton();
    written.motion = out;
    written.source = a.output;
    if (out.frame_count >= 4) {
      const MeasuredMotion mm = measure_motion(written);
      const Contacts c = detect_contacts(mm);
      std::vector<int> joints;
      std::vector<std::vector<char>> flags;
      for (const auto& fj : c.joints) {
        joints.push_back(fj.joint_index);
        flags.push_back(fj.contact);
      }
      const PlantFigures p = plant_figures(mm, joints, flags);
      auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
      motion_summary["contact_share_left"] = c.foot_share[0];
      motion_summary["contact_share_right"] = c.foot_share[1];
      motion_summary["plant_runs"] = p.runs;
      motion_summary["plant_drift_mean_L"] = num(p.drift_mean);
      motion_summary["plant_drift_max_L"] = num(p.drift_max);
      motion_summary["sliding_mean_H_per_s"] = num(p.sliding_mean);
      motion_summary["sliding_p95_H_per_s"] = num(p.sliding_p95);
    }
  } else {
    Progress bar("sample", a.count);
    out = sampler.sample_postures(a.count, counts, threads, [&](int done, int) { bar.update(done); });
    bar.finish();
  }
  nlohmann::json goals_summary;
  if (!a.goals.empty()) {
    const std::vector<PostureGoal> goals = parse_goals(read_text_file(a.goals), a.goals);
    const RegionPenaltyModel fields(*model, opt.region);
    Progress bar("goals", out.frame_count);
    std::vector<std::vector<GoalResidual>> per_goal;
    int inside = 0;
    for (int f = 0; f < out.frame_count; ++f) {
      const GoalSolveReport r = solve_posture_goals(sampler, fields, goals, out.frame(f).data());
      if (per_goal.empty()) per_goal.resize(r.goals.size());
      for (std::size_t g = 0; g < r.goals.size(); ++g) per_goal[g].push_back(r.goals[g]);
      inside += r.verdict.outside.empty() && !r.verdict.degenerate;
      bar.update(f + 1);
    }
    bar.finish();
    auto& gj = goals_summary["goals"] = nlohmann::json::array();
    for (const auto& v : per_goal) {
      int met = 0;
      double worst = 0, sum = 0, worst_units = 0;
      for (const auto& r : v) {
        met += r.met;
        worst = std::max(worst, r.residual_h);
        worst_units = std::max(worst_units, r.residual);
        sum += r.residual_h;
      }
      gj.push_back({{"goal", v.front().goal},
                    {"met", met},
                    {"of", v.size()},
                    {"mean_residual_H", sum / static_cast<double>(v.size())},
                    {"max_residual_H", worst},
                    {"max_residual", worst_units}});
      std::cerr << fmt::format("goal {}: met in {} of {} postures (within {} H), residual mean {:.4f} H, max {:.4f} H ({:.3g} file units)\n",
                               v.front().goal, met, v.size(), GoalSolveOptions{}.tolerance_h, sum / static_cast<double>(v.size()), worst, worst_units);
    }
    goals_summary["postures_inside_after"] = inside;
    std::cerr << fmt::format("goals: {} of {} solved postures have every joint inside its region\n", inside, out.frame_count);
  }
  write_output(a.output, write_motion_for(a.output, sampler.skeleton(), out));  // BVH, or glTF for .glb/.gltf
  if (!a.filmstrip.empty()) {
    FilmstripOptions fo;
    fo.views = {FilmstripView::Front, FilmstripView::Side};
    fo.frames = evenly_spaced_frames(out.frame_count, std::min(out.frame_count, 20));
    fo.title = fmt::format("vtmotion sample --method {} --seed {} ({})", a.method, a.seed,
                           std::filesystem::path(a.skeleton.back()).filename().string());
    fo.figure_height_px = 120;
    write_output(a.filmstrip, draw_filmstrip(sampler.skeleton(), out, fo).svg);
  }
  if (!a.view.empty()) {
    // The postures (or the motion) on a page, bones coloured by their region state.
    ViewPageOptions vo;
    vo.three_dir = resolve_three_dir("");
    const RegionModel shipped = model ? RegionModel{} : read_default_model();
    vo.model = model ? &*model : &shipped;
    vo.detect_contacts = a.motion;
    vo.title = fmt::format("vtmotion sample --method {} --seed {}", a.method, a.seed);
    MotionFile m;
    m.skeleton = sampler.skeleton();
    m.motion = out;
    m.source = a.output;
    write_output(a.view, build_view_page({ViewMotion{fmt::format("sample --method {}", a.method), std::move(m), nullptr,
                                                     a.motion ? std::nullopt : std::optional<std::vector<ViewContacts>>(
                                                                                       std::vector<ViewContacts>{})}},
                                         vo)
                             .html);
  }
  nlohmann::json j;
  j["skeleton"] = a.skeleton.back();
  j["profile"] = sampler.mapping().profile;
  j["method"] = a.method;
  j["seed"] = a.seed;
  j["model"] = model_path;
  j["frames"] = out.frame_count;
  j["frame_time"] = out.frame_time;
  j["counts"] = counts_json(counts);
  {
    auto& dj = j["joints"] = nlohmann::json::array();
    for (std::size_t k = 0; k < sampler.joints().size(); ++k)
      dj.push_back({{"joint", sampler.joints()[k].name}, {"drawn", static_cast<bool>(sampler.drawn()[k])}});
  }
  if (*method == SampleMethod::box) j["box"] = box.source;
  if (a.motion) j["motion"] = motion_summary;
  if (!a.goals.empty()) j["goals"] = goals_summary;
  if (!a.summary.empty()) write_output(a.summary, json_text(j) + "\n");
  const long long redrawn = counts.attempts - counts.postures;
  std::cerr << fmt::format("{} {}: {} {} ({} attempts, {} redrawn, {} never passed) -> {}\n", a.method,
                           sampler.mapping().profile, out.frame_count, a.motion ? "frames" : "postures", counts.attempts,
                           redrawn, counts.exhausted, a.output);
  return 0;
}

// --seed as written: decimal digits within 2^64 - 1, so that two different texts never give one seed
// (CLI11 read -1, 1e23 and 2^64 all as 2^64 - 1).
CLI::Validator seed_text() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
          return "'" + text + "' is not a whole number from 0 to 2^64 - 1";
        std::uint64_t v = 0;
        if (std::from_chars(text.data(), text.data() + text.size(), v).ec == std::errc::result_out_of_range)
          return "'" + text + "' is above 2^64 - 1 = 18446744073709551615";
        return {};
      },
      "INTEGER in [0, 2^64 - 1]");
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "Random postures for a skeleton, one per frame, drawn from the feasible regions of a region model (method vt: "
      "every joint's (zeta, omega) from its learned density, placed with the skeleton's bone lengths, turned into "
      "Euler angles in the skeleton's channel orders; postures with a joint outside its region, checked as `check` "
      "does, or intersecting themselves, capsules around the bones, are redrawn), or by a baseline: uniform random "
      "Euler angles, or per-channel Euler boxes from training data (--method box --train FILES). The same seed gives "
      "the same file on any machine. With --motion, a smooth random motion through the regions (joint speeds bounded by "
      "learned percentiles, feet planted while they carry the body). Exit codes: 0 done, "
      "1 a bad input file or another error, 2 bad usage.");
  auto a = std::make_shared<SampleArgs>();
  app.add_option("--skeleton", a->skeleton, "the skeleton: FILE.bvh or SKELETON.asf MOTION.amc (any mapped humanoid rig)")
      ->required()
      ->expected(1, 2);
  app.add_option("--model", a->model, "region model (default: the shipped model)");
  add_model_table_option(app, a->table);
  app.add_option("--count", a->count, "number of postures")->default_val(100)->check(CLI::Range(0, 10000000));
  app.add_option("--seed", a->seed, "random seed, an integer from 0 to 2^64 - 1")->default_val(1)->check(seed_text());
  app.add_option("--method", a->method, "vt, uniform or box")->default_val("vt");
  app.add_option("-o,--output", a->output, "output BVH, or glTF 2.0 when it ends in .glb or .gltf")->required();
  app.add_option("--summary", a->summary, "JSON: how many postures were redrawn, per reason");
  app.add_option("--filmstrip", a->filmstrip, "SVG filmstrip of 20 postures (front and side)");
  app.add_option("--view", a->view, "also write a viewer page (vtmotion view) playing the postures or the motion; three.js "
                                    "from $VTMOTION_THREE_DIR or build/threejs");
  app.add_option("--train", a->train, "training motions for --method box (files, folders, @lists)");
  app.add_option("--asf-limits", a->asf_limits, "method box: the ASF's joint limits instead of --train (the skeleton read from that ASF)");
  app.add_option("--keep", a->keep, "joints kept from --pose: legs, arms, spine, left-leg, ..., or joint names (comma-separated)");
  app.add_option("--pose", a->pose, "FILE[:FRAME], the posture --keep takes joints from");
  app.add_option("--threads", a->threads, "threads (0 = all cores)")->default_val(1)->check(CLI::Range(0, 1024));
  app.add_option("--max-attempts", a->max_attempts, "draws per posture before the last is kept")->default_val(1000)->check(CLI::Range(1, 100000000));
  app.add_flag("--no-floor", a->no_floor, "do not put the lowest foot point on the floor");
  app.add_flag("--random-heading", a->random_heading, "turn each posture about the up axis by a random angle");
  app.add_flag("--no-reject", a->no_reject, "vt: keep every draw (no region check, no self-intersection test)");
  app.add_flag("--reject", a->reject, "uniform, box: redraw postures outside a region or intersecting themselves, as vt does");
  app.add_option("--profile", a->profile, "rig profile name or profile JSON file (default: the best built-in)");
  app.add_option("--goals", a->goals,
                 "JSON goals {\"goals\": [{\"joint\": \"LeftHand\", \"at\": [x, y, z]}, {\"feet_on_floor\": true}]}: each "
                 "posture is moved to meet them, inside its regions (Ceres, the regions' penalty); residuals in the summary");
  app.add_flag("--motion", a->motion, "a smooth random motion instead of postures");
  app.add_option("--frames", a->frames, "frames of the motion")->default_val(300)->check(CLI::Range(1, 10000000));
  app.add_option("--fps", a->fps, "frame rate of the motion")->default_val(30.0)->check(number_in(1.0, 1000.0));
  app.add_option("--speeds", a->speeds, "joint speed percentiles, JSON (default: constraints/default-speeds.json)");
  app.add_option("--speed-data", a->speed_data, "learn the joint speeds from these motions instead (files, folders, @lists)");
  app.add_option("--write-speeds", a->write_speeds, "write the joint speeds used (JSON) to this file");
  app.add_option("--density-power", a->power, "draw cells by smoothed count^P (1: the learned density; 2-3: more typical postures)")->default_val(1.0)->check(number_in(0.1, 10.0));
  run = [=] { return run_sample(*a); };
}
Register reg("sample", setup);

}  // namespace
}  // namespace vtmotion::cli
