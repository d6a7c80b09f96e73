// vtmotion retarget SOURCE... -o OUT (--target TARGET.bvh | --scale SPEC) [--method vt|ik|copy] ...
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "cli/region_options.hpp"
#include "cli/view_options.hpp"
#include "vtmotion/body_scale.hpp"
#include "vtmotion/charts.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/filmstrip.hpp"
#include "vtmotion/gltf_writer.hpp"
#include "vtmotion/humanoid_test.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/metrics.hpp"
#include "vtmotion/retarget.hpp"
#include "vtmotion/view_page.hpp"

namespace vtmotion::cli {
namespace {

struct RetargetArgs {
  std::vector<std::string> inputs;
  std::string output, target, scale, map, source_map, model, method = "vt", summary, frames, weights, hands = "relative",
                                                              filmstrip, view, table;
  bool no_contacts = false, minimal_channels = false;
  int jobs = 0;
};

nlohmann::json summary_json(const RetargetResult& r, const std::string& source, const std::string& output,
                            const CheckResult* before, const CheckResult* after, FrameRange range,
                            const std::optional<ScoreResult>& score, const std::string& score_error) {
  const RetargetSummary& s = r.summary;
  nlohmann::json j;
  j["source"] = source;
  j["output"] = output;
  j["method"] = s.method;
  j["source_profile"] = s.source_profile;
  j["target_profile"] = s.target_profile;
  j["frames"] = s.frames;
  j["first_frame"] = range.begin;  // output frame k is source frame first_frame + k * frame_step
  j["frame_step"] = range.step;
  j["frame_time"] = r.motion.frame_time;
  j["leg_ratio"] = s.leg_ratio;
  j["source_height"] = s.source_height;
  j["target_height"] = s.target_height;
  j["source_reference"] = s.source_reference;
  j["target_reference"] = s.target_reference;
  j["added_pose_frame"] = s.added_pose_frame;
  auto& m = j["mapped"] = nlohmann::json::array();
  for (const auto& [t, src] : s.mapped) m.push_back({{"target", t}, {"source", src}});
  j["target_unmapped"] = s.target_unmapped;
  j["target_bridges"] = s.target_bridges;
  j["term_cost"] = s.term_cost;
  auto& c = j["contacts"] = nlohmann::json::array();
  for (const auto& fc : s.contacts)
    c.push_back({{"joint", fc.joint},
                 {"target_joint", fc.target_joint},
                 {"frames", fc.frames},
                 {"share", fc.share},
                 {"runs", fc.runs},
                 {"intervals", fc.intervals}});
  auto share = [](const CheckResult& cr) {
    long long out = 0, all = 0;
    for (const auto& jc : cr.joints) {
      out += jc.outside_frames;
      all += jc.frames - jc.undefined_frames;
    }
    return all ? double(out) / all : 0.0;
  };
  if (before && after) {
    j["outside_share_source"] = share(*before);
    j["outside_share_output"] = share(*after);
    auto& per = j["outside_by_joint"] = nlohmann::json::object();
    for (const auto& jc : after->joints) {
      double src = 0;
      for (const auto& b : before->joints)
        if (b.joint == jc.joint) src = b.outside_share;
      per[jc.joint] = {{"source", src}, {"output", jc.outside_share}};
    }
  }
  // The figures of `vtmotion score` on the written file (the same code, the same contact rule).
  if (score) j["score"] = nlohmann::json::parse(score_json(*score));
  else j["score_error"] = score_error;
  j["solver_iterations"] = s.solver_iterations;
  j["terminations"] = s.terminations;
  j["unconverged_frames"] = s.unconverged_frames;
  j["feasibility_terms"] = s.feasibility_terms;
  j["seconds_solve"] = s.seconds_solve;
  j["seconds_total"] = s.seconds_total;
  j["frames_per_second"] = s.seconds_solve > 0 ? s.frames / s.seconds_solve : 0.0;
  j["ms_per_frame"] = s.frames ? 1000.0 * s.seconds_solve / s.frames : 0.0;
  return j;
}

// Source and result stacked: the same frames, one filmstrip each.
std::string side_by_side(const MotionFile& source, const RetargetResult& r, FrameRange range,
                         const std::string& title_source, const std::string& title_result) {
  FilmstripOptions fo;
  fo.views = {FilmstripView::Front, FilmstripView::Side};
  const std::vector<int> rows = evenly_spaced_frames(r.motion.frame_count, 8);
  fo.frames = rows;
  fo.title = title_result;
  const Filmstrip b = draw_filmstrip(r.skeleton, r.motion, fo);
  FilmstripOptions fs = fo;
  fs.frames.clear();
  for (int f : rows) fs.frames.push_back(range.begin + f * range.step);
  fs.title = title_source;
  const Filmstrip a = draw_filmstrip(source.skeleton, source.motion, fs);
  return stack_vertically({{a.svg, a.width_px, a.height_px}, {b.svg, b.width_px, b.height_px}});
}

// Source (the retargeted frames) and result side by side, contacts from the retarget.
std::string view_page(const RetargetArgs& a, const MotionFile& source, const RetargetResult& r, FrameRange range,
                      const std::string& source_name, const std::string& output, const RegionModel* model) {
  ViewPageOptions vo;
  vo.three_dir = resolve_three_dir("");
  std::optional<RegionModel> own;
  if (!model) {
    own = load_model_or_default(a.model, nullptr, a.table);
    model = &*own;
  }
  vo.model = model;
  vo.title = "vtmotion retarget: " + source_name + " -> " + output;
  std::vector<ViewContacts> contacts;
  for (const auto& c : r.summary.contacts) contacts.push_back({c.joint, c.intervals});
  ViewMotion src, out;
  src.name = "source: " + std::filesystem::path(source_name).filename().string();
  src.motion.skeleton = source.skeleton;
  src.motion.source = source.source;
  src.motion.motion.channel_count = source.motion.channel_count;
  src.motion.motion.frame_time = source.motion.frame_time * range.step;
  for (int f = range.begin; f < range.end; f += range.step) {
    const auto row = source.motion.frame(f);
    src.motion.motion.values.insert(src.motion.motion.values.end(), row.begin(), row.end());
    ++src.motion.motion.frame_count;
  }
  src.contacts = contacts;
  out.name = a.method + ": " + std::filesystem::path(output).filename().string();
  out.motion.skeleton = r.skeleton;
  out.motion.motion = r.motion;
  out.motion.source = output;
  out.contacts = contacts;
  return build_view_page({src, out}, vo).html;
}

// The command line checked and parsed before any file is read: every mistake in it is a usage error.
struct Usage {
  RetargetMethod method = RetargetMethod::vt;
  RetargetWeights weights;
  FrameRange frames{};
  bool hands_absolute = false;
  std::map<std::string, double> scale;  // --scale, parsed
};

Usage parse_usage(const RetargetArgs& a) {
  Usage u;
  if (a.target.empty() == a.scale.empty())
    throw UsageError(a.target.empty() ? "give the target body: --target TARGET.bvh or --scale SPEC"
                                      : "give --target TARGET.bvh or --scale SPEC, not both");
  if (a.output.empty()) throw UsageError("-o: give a file name ('-' for standard output)");
  const auto method = parse_retarget_method(a.method);
  if (!method) throw UsageError("--method: must be vt, ik or copy, not '" + a.method + "'");
  u.method = *method;
  if (!a.weights.empty()) {
    try {
      parse_weights(a.weights, u.weights);
    } catch (const Error& e) {
      throw UsageError(std::string("--weights: ") + e.what());
    }
  }
  if (!a.frames.empty()) u.frames = frame_range_argument(a.frames, false);
  if (a.hands != "relative" && a.hands != "absolute")
    throw UsageError("--hands: must be relative or absolute, not '" + a.hands + "'");
  u.hands_absolute = a.hands == "absolute";
  if (!a.scale.empty()) {
    // A segment named twice is a mistake (a group then one of its segments is an override).
    std::vector<std::string> keys;
    std::stringstream items(a.scale);
    for (std::string item; std::getline(items, item, ',');) {
      const std::string key = item.substr(0, item.find('='));
      if (!key.empty() && std::find(keys.begin(), keys.end(), key) != keys.end())
        throw UsageError("--scale: '" + key + "' is given twice");
      keys.push_back(key);
    }
    try {
      u.scale = parse_scale_spec(a.scale);
    } catch (const Error& e) {
      throw UsageError(std::string("--scale: ") + e.what());
    }
  }
  return u;
}

// One source (a BVH, or SKELETON.asf MOTION.amc) and what it writes.
struct Job {
  std::vector<std::string> inputs;
  std::string output, summary;
};

bool several_sources(const RetargetArgs& a) {
  const bool asf_pair = a.inputs.size() == 2 && (a.inputs[0].ends_with(".asf") || a.inputs[1].ends_with(".asf"));
  return a.inputs.size() > 1 && !asf_pair;
}

bool has_suffix(const std::string& s, const char* suffix) {
  std::string e = std::filesystem::path(s).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == suffix;
}

// Every job's files, named before any work. With several sources -o and --summary are folders, each
// source writing its stem there.
std::vector<Job> plan_jobs(const RetargetArgs& a) {
  namespace fs = std::filesystem;
  if (!several_sources(a)) return {{a.inputs, a.output, a.summary}};
  if (!a.filmstrip.empty() || !a.view.empty())
    throw UsageError(std::string(a.view.empty() ? "--filmstrip" : "--view") +
                     " shows one retarget: give one source (several sources write only BVH and summaries)");
  auto folder = [](const std::string& path, const char* option, const char* ext) {
    std::error_code ec;
    if (path == "-" || has_suffix(path, ext) || (fs::exists(path, ec) && !fs::is_directory(path, ec)))
      throw UsageError(std::string("with several sources, ") + option + " names a folder, not '" + path +
                       "' (one file per source is written in it)");
  };
  folder(a.output, "-o", ".bvh");
  if (!a.summary.empty()) folder(a.summary, "--summary", ".json");
  std::vector<Job> jobs;
  for (const auto& in : a.inputs) {
    const std::string stem = fs::path(in).stem().string();
    Job j{{in}, (fs::path(a.output) / (stem + ".bvh")).string(), ""};
    if (!a.summary.empty()) j.summary = (fs::path(a.summary) / (stem + ".json")).string();
    jobs.push_back(std::move(j));
  }
  return jobs;
}

// What the run reads and writes, checked together (outputs.hpp) before any work.
void check_files(const RetargetArgs& a, const std::vector<Job>& jobs) {
  RunFiles files;
  for (const Job& j : jobs) files.inputs(j.inputs, "SOURCE");
  if (!a.target.empty()) files.input(a.target, "--target");
  if (!a.map.empty() && !find_builtin_profile(a.map)) files.input(a.map, "--map file");
  if (!a.source_map.empty() && !find_builtin_profile(a.source_map)) files.input(a.source_map, "--source-map file");
  if (!a.model.empty()) files.input(a.model, "--model");
  const bool several = jobs.size() > 1;
  for (const Job& j : jobs) {
    files.output(j.output, several ? "the output of " + j.inputs.back() : std::string("-o"));
    if (!j.summary.empty()) files.output(j.summary, several ? "the summary of " + j.inputs.back() : std::string("--summary"));
  }
  if (!a.filmstrip.empty()) files.output(a.filmstrip, "--filmstrip");
  if (!a.view.empty()) files.output(a.view, "--view");
  files.check();
  if (!several) {
    for (const auto& [path, option] : {std::pair{a.output, "-o"}, {a.summary, "--summary"}, {a.filmstrip, "--filmstrip"},
                                       {a.view, "--view"}})
      require_writable_place(path, option);
  }
}

// The target rig profile's refusal names retarget's own options (the library names --profile).
[[noreturn]] void rethrow_not_humanoid(const NotHumanoidError& e, const RetargetArgs& a) {
  const bool is_target = !a.target.empty() && e.file() == a.target;
  throw Error(e.file() + ": not a humanoid (" + e.reason() + "); give a rig profile to map it anyway: " +
              (is_target ? "--map" : "--source-map") + " generic, or a profile file");
}

int run_one(const RetargetArgs& a, const Usage& u, const Job& job, const RegionModel* model,
            const RegionPenaltyModel* fields, bool progress, std::string* summary_text) {
  const std::vector<std::string>& inputs = job.inputs;
  const std::string& output = job.output;
  const MotionFile source = load_motion(inputs);
  if (source.motion.frame_count == 0) throw Error(inputs.back() + ": the motion has no frames: nothing to retarget");
  if (!a.view.empty()) resolve_three_dir("");  // fail before the work when three.js is missing
  RigProfile src_storage, tgt_storage;
  RetargetOptions opt;
  opt.source_profile = resolve_profile(a.source_map, src_storage);
  opt.target_profile = resolve_profile(a.map, tgt_storage);
  MotionFile target;
  if (!a.target.empty()) {
    target = load_motion({a.target});
  } else {
    const HumanoidMapping ms = map_humanoid(source.skeleton, opt.source_profile);
    target.skeleton = scale_skeleton(source.skeleton, ms, u.scale);
    target.motion = source.motion;  // same channels: frame 0 serves when the rest pose is not standing
    target.source = "scaled(" + a.scale + ")";
    opt.target_profile = opt.source_profile;
  }
  opt.method = u.method;
  opt.weights = u.weights;
  opt.frames = u.frames;
  opt.hands_absolute = u.hands_absolute;
  opt.contacts = !a.no_contacts;
  opt.model = model;
  opt.fields = fields;
  std::unique_ptr<Progress> bar;
  if (progress) {
    bar = std::make_unique<Progress>("retarget " + std::filesystem::path(inputs.back()).filename().string(), 1);
  }
  const auto t0 = std::chrono::steady_clock::now();
  opt.progress = [&](int done, int total) {
    if (!progress || !stderr_is_terminal() || (done % 50 != 0 && done != total)) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "\rretarget: %d/%d frames, %.0f frames/s", done, total, s > 0 ? done / s : 0.0);
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
  std::optional<RetargetResult> result;
  try {
    result = retarget(source, target, opt);
  } catch (const NotHumanoidError& e) {
    rethrow_not_humanoid(e, a);
  }
  RetargetResult& r = *result;
  const BvhWriteOptions wo = a.minimal_channels ? BvhWriteOptions{} : retarget_write_options();
  const std::string bvh = write_motion_for(output, r.skeleton, r.motion, wo);  // BVH, or glTF for .glb/.gltf
  std::optional<CheckResult> before, after;
  if (model) {
    CheckOptions co;
    co.profile = opt.source_profile;
    MotionFile src_cut = source;
    if (!a.frames.empty()) {
      // Only the retargeted frames.
      const FrameRange fr = resolve(opt.frames, source.motion.frame_count);
      Motion m;
      m.channel_count = source.motion.channel_count;
      m.frame_time = source.motion.frame_time;
      for (int f = fr.begin; f < fr.end; ++f) {
        auto row = source.motion.frame(f);
        m.values.insert(m.values.end(), row.begin(), row.end());
        ++m.frame_count;
      }
      src_cut.motion = std::move(m);
    }
    before = check_motion(src_cut, *model, co);
    MotionFile produced;
    produced.skeleton = r.skeleton;
    produced.motion = r.motion;
    produced.source = output;
    co.profile = opt.target_profile;
    after = check_motion(produced, *model, co);
  }
  const FrameRange range = resolve(opt.frames, source.motion.frame_count);
  // The summary's figures: the scoring code on the written file against the source.
  std::optional<ScoreResult> score;
  std::string score_error;
  try {
    ScoreOptions so;
    so.time_offset = range.begin * source.motion.frame_time;
    so.source.profile = opt.source_profile;
    so.output.profile = opt.target_profile;
    score = score_motion(measure_motion(source), measure_motion(parse_bvh(bvh, output)), so);
  } catch (const std::exception& e) {
    score_error = e.what();
  }
  // The page is made before anything is written, so a failure leaves no output.
  const std::string page = a.view.empty() ? std::string() : view_page(a, source, r, range, inputs.back(), output, model);
  write_output(output, bvh);
  const nlohmann::json j = summary_json(r, inputs.back(), output, before ? &*before : nullptr, after ? &*after : nullptr,
                                        range, score, score_error);
  if (!job.summary.empty() && summary_text) *summary_text = j.dump(2) + "\n";
  if (!a.filmstrip.empty())
    write_output(a.filmstrip, side_by_side(source, r, range, "source: " + inputs.back(), a.method + ": " + output));
  if (!a.view.empty()) write_output(a.view, page);
  // One line for people, the figures from the scoring code on the written file.
  std::cout << fmt::format("{} -> {}: {} frames, {} ({} -> {} profile)", inputs.back(), output, r.summary.frames,
                           r.summary.method, r.summary.source_profile, r.summary.target_profile);
  if (score)
    std::cout << fmt::format(", plant drift {:.4f} L (max {:.4f}), contact speed {:.4f} H/s, jerk ratio {:.2f}",
                             score->output_plant.drift_mean, score->output_plant.drift_max,
                             score->output_plant.sliding_mean, score->jerk_ratio);
  else
    std::cout << " (not scored: " << score_error << ")";
  if (before && after)
    std::cout << fmt::format(", outside {:.2f}% -> {:.2f}%", 100 * j["outside_share_source"].get<double>(),
                             100 * j["outside_share_output"].get<double>());
  if (r.summary.unconverged_frames > 0)
    std::cout << fmt::format(", {} frames not converged", r.summary.unconverged_frames);
  std::cout << fmt::format(", {:.0f} frames/s\n", j["frames_per_second"].get<double>());
  if (r.summary.unconverged_frames > 0)
    std::cerr << fmt::format("warning: {}: {} of {} frames stopped at the iteration cap ({}) without converging\n",
                             output, r.summary.unconverged_frames, r.summary.frames, r.summary.max_iterations);
  return 0;
}

int run_retarget(const RetargetArgs& a) {
  const Usage u = parse_usage(a);
  const std::vector<Job> jobs = plan_jobs(a);
  check_files(a, jobs);
  std::optional<RegionModel> model;
  std::optional<RegionPenaltyModel> fields;
  const bool wants_model = u.method == RetargetMethod::vt || !a.model.empty() || !a.summary.empty();
  std::string model_path;
  if (wants_model) model = load_model_or_default(a.model, &model_path, a.table);
  // The penalty's distance fields, cached next to the model file (rebuilt where the cache is stale).
  if (u.method == RetargetMethod::vt)
    fields.emplace(*model, FeasibleRegionOptions{}, RegionDistanceFieldOptions{},
                   model_path.empty() ? std::filesystem::path{} : distance_field_cache_folder(model_path));
  if (jobs.size() == 1) {
    std::string summary;
    run_one(a, u, jobs[0], model ? &*model : nullptr, fields ? &*fields : nullptr, true, &summary);
    if (!a.summary.empty()) write_output(a.summary, summary);
    return 0;
  }
  // Several BVH sources with -o DIR: in parallel, a failing file reported and skipped.
  std::error_code ec;
  std::filesystem::create_directories(a.output, ec);
  if (!std::filesystem::is_directory(a.output)) throw Error("cannot make the folder '" + a.output + "'");
  if (!a.summary.empty()) {
    std::filesystem::create_directories(a.summary, ec);
    if (!std::filesystem::is_directory(a.summary)) throw Error("cannot make the folder '" + a.summary + "'");
  }
  const int threads = a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::atomic<std::size_t> next{0};
  std::atomic<int> failed{0};
  std::mutex io;
  auto worker = [&] {
    for (std::size_t i; (i = next++) < jobs.size();) {
      const Job& job = jobs[i];
      try {
        std::string summary;
        run_one(a, u, job, model ? &*model : nullptr, fields ? &*fields : nullptr, false, &summary);
        if (!job.summary.empty()) write_output(job.summary, summary);
      } catch (const std::exception& e) {
        std::lock_guard lock(io);
        std::cerr << "error: " << job.inputs.back() << ": " << e.what() << " (skipped)\n";
        ++failed;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::min<int>(threads, static_cast<int>(jobs.size())); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  return failed ? 1 : 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "Retarget a motion onto another body or rig and write Euler-angle BVH in the target's channel orders. "
      "Bones are matched as world directions between joints of the same canonical name, so rest pose and local "
      "axes do not matter; planted feet stay on one point on the floor; with --method vt (default) every joint is "
      "kept inside its feasible region. SOURCE is BVH or SKELETON.asf MOTION.amc; several BVH sources with -o DIR "
      "run in parallel (--jobs).");
  auto a = std::make_shared<RetargetArgs>();
  app.add_option("SOURCE", a->inputs, "source motion(s): FILE.bvh..., or SKELETON.asf MOTION.amc")->required();
  app.add_option("-o,--output", a->output, "output BVH, or glTF 2.0 when it ends in .glb or .gltf (a folder of BVHs with several sources)")->required();
  app.add_option("--target", a->target, "target body: a BVH whose hierarchy and offsets are used (its motion is ignored, "
                                        "except frame 0 when its rest pose is not a posture)");
  app.add_option("--scale", a->scale,
                 "target body: the source scaled by segment, e.g. thigh=1.4,shin=0.8 (segments: thigh shin foot "
                 "upperarm forearm hand spine neck head hips shoulders; groups legs arms all)");
  app.add_option("--map", a->map, "target rig profile: a built-in name or a mapping file (JSON, see docs/notes/retarget.md)");
  app.add_option("--source-map", a->source_map, "source rig profile: a built-in name or a mapping file");
  app.add_option("--model", a->model, "region model (default: the shipped constraints/default-model.json)");
  add_model_table_option(app, a->table);
  app.add_option("--method", a->method, "vt (default: everything), ik (no feasibility term) or copy (rotations copied)");
  app.add_option("--summary", a->summary, "write a JSON summary (mapping, contacts planted, costs, outside shares, frames not converged, speed, and under \"score\" the figures of vtmotion score on the written file)");
  app.add_option("--frames", a->frames, "source frames A:B, half-open, 0-based");
  app.add_option("--weights", a->weights,
                 "term weights, e.g. contact=3000,feasibility=10 (pose contact floor root end_effector feasibility "
                 "velocity acceleration root_velocity prior; defaults in docs/notes/retarget.md)");
  app.add_option("--hands", a->hands, "relative (default: hands follow the pose) or absolute (hands at the source's "
                                      "hand positions, scaled like the root)");
  app.add_flag("--no-contacts", a->no_contacts, "do not plant feet");
  app.add_flag("--minimal-channels", a->minimal_channels,
               "write position channels only where they vary (OFFSET 0 there), not the target's channel list: three.js "
               "adds OFFSET and position channels, so a rig whose joints all have them (Bandai Namco) loads with "
               "doubled bones otherwise, as the rig's own files do");
  app.add_option("--filmstrip", a->filmstrip, "also write an SVG filmstrip: source and result, one above the other");
  app.add_option("--view", a->view,
                 "also write a viewer page (HTML, see vtmotion view): source and result side by side, contacts from "
                 "this retarget; three.js from $VTMOTION_THREE_DIR or build/threejs");
  app.add_option("--jobs", a->jobs, "parallel files with several sources (default 0: all cores)")->check(non_negative());
  run = [a] { return run_retarget(*a); };
}
Register reg("retarget", setup);

}  // namespace
}  // namespace vtmotion::cli
