// vtmotion sample-eval --skeleton SKEL --model M --heldout-model H --heldout DATA... [--training DATA...]
//   [--box-train DATA...]: how natural sampled postures are, per method, against real postures of people
//   neither model nor sampler saw.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/filmstrip.hpp"
#include "vtmotion/foot_contact.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/sampling.hpp"
#include "vtmotion/sampling_eval.hpp"

namespace vtmotion::cli {
namespace {

struct EvalArgs {
  std::vector<std::string> skeleton, heldout, training, box_train;
  std::string model, heldout_model, output, json, filmstrips, label, asf_limits;
  int count = 1000, step = 4, max_real = 20000, threads = 1;
  double power = 1.0;
  std::uint64_t seed = 1;
};

struct RealSet {
  std::vector<double> features;
  int postures = 0, inside = 0, inside_heldout = 0, intersecting = 0, files = 0;
};

// Every step-th motion frame of the files (the added T-pose frame 0 left out), features and checks.
RealSet read_real(const std::vector<std::string>& paths, int step, const RegionModel& model, const RegionModel& heldout,
                  const Eigen::Vector3d& up, const std::string& profile) {
  RealSet s;
  for (const auto& in : collect_motion_inputs(paths)) {
    MotionFile m = load_motion_input(in);
    const HumanoidMapping map = map_humanoid(m.skeleton);
    if (map.profile != profile) continue;  // other rigs: not comparable joint by joint
    // Keep every step-th frame after a cgspeed T-pose.
    std::vector<std::vector<Eigen::Vector3d>> first;
    KinematicsWorkspace<double> ws;
    for (int f = 0; f < std::min(4, m.motion.frame_count); ++f) {
      forward_kinematics(m.skeleton, m.motion.frame(f).data(), ws);
      first.push_back(ws.world_position);
    }
    const PostureFeatures feat(m.skeleton, map, up);
    const int begin = first_frame_is_added_pose(first, m.skeleton.rest_height()) ? 1 : 0;
    // The same checks as for sampled postures, on the file's own skeleton and calibration (its rest pose, or
    // frame 0 when that is not standing, as `check` takes it).
    SampleOptions o;
    std::optional<PostureSampler> jt, jh;
    try {
      jt.emplace(m, &model, o);
      jh.emplace(m, &heldout, o);
    } catch (const Error&) {
      continue;
    }
    for (int f = begin; f < m.motion.frame_count; f += step) {
      forward_kinematics(m.skeleton, m.motion.frame(f).data(), ws);
      const PostureVerdict v = jt->judge_positions(ws.world_position.data());
      const PostureVerdict w = jh->judge_positions(ws.world_position.data());
      s.inside += v.outside.empty() && !v.degenerate;
      s.inside_heldout += w.outside.empty() && !w.degenerate;
      s.intersecting += v.intersection.has_value();
      ++s.postures;
      const std::size_t at = s.features.size();
      s.features.resize(at + 3 * static_cast<std::size_t>(feat.joint_count()));
      feat.features(ws.world_position.data(), s.features.data() + at);
    }
    ++s.files;
  }
  return s;
}

std::vector<double> evenly(const std::vector<double>& rows, int joints, int max_rows) {
  const std::size_t w = 3 * static_cast<std::size_t>(joints), n = rows.size() / w;
  if (n <= static_cast<std::size_t>(max_rows)) return rows;
  std::vector<double> out;
  for (int i = 0; i < max_rows; ++i) {
    const std::size_t r = static_cast<std::size_t>(i) * n / static_cast<std::size_t>(max_rows);
    out.insert(out.end(), rows.begin() + static_cast<std::ptrdiff_t>(r * w), rows.begin() + static_cast<std::ptrdiff_t>((r + 1) * w));
  }
  return out;
}

int run_eval(const EvalArgs& a) {
  const MotionFile skeleton = load_motion(a.skeleton);
  const RegionModel model = read_region_model(a.model), heldout = read_region_model(a.heldout_model);
  SampleOptions base;
  base.seed = a.seed;
  base.density_power = a.power;
  const PostureSampler judge_train(skeleton, &model, base), judge_held(skeleton, &heldout, base);
  const std::string profile = judge_train.mapping().profile;
  const PostureFeatures feat(judge_train.skeleton(), judge_train.mapping(), judge_train.up());
  const int nj = feat.joint_count();

  RealSet held = read_real(a.heldout, a.step, model, heldout, judge_train.up(), profile);
  if (held.postures == 0) throw Error("--heldout: no motion on the rig of the skeleton (" + profile + ")");
  const std::vector<double> reference = evenly(held.features, nj, a.max_real);

  std::vector<SampleEvaluation> rows;
  nlohmann::json j;
  j["skeleton"] = a.skeleton.back();
  j["profile"] = profile;
  j["model"] = a.model;
  j["heldout_model"] = a.heldout_model;
  j["heldout_postures"] = held.postures;
  j["reference_postures"] = reference.size() / (3 * static_cast<std::size_t>(nj));
  j["count"] = a.count;
  j["seed"] = a.seed;
  std::vector<MotionFile> box_files;
  ChannelBox box;
  if (!a.asf_limits.empty()) {
    box = channel_box_from_asf(skeleton.skeleton, read_asf(a.asf_limits));
  } else if (!a.box_train.empty()) {
    for (const auto& in : collect_motion_inputs(a.box_train)) box_files.push_back(load_motion_input(in));
    std::vector<const MotionFile*> ptrs;
    for (const auto& f : box_files) ptrs.push_back(&f);
    box = channel_box_from_motions(skeleton.skeleton, ptrs);
  }
  std::vector<SampleMethod> methods{SampleMethod::vt};
  if (!a.box_train.empty() || !a.asf_limits.empty()) methods.push_back(SampleMethod::box);
  methods.push_back(SampleMethod::uniform);
  for (SampleMethod method : methods) {
    SampleOptions o = base;
    o.method = method;
    o.reject_outside = o.reject_self_intersection = method == SampleMethod::vt;
    if (method == SampleMethod::box) o.box = &box;
    const PostureSampler sampler(skeleton, &model, o);
    SampleCounts counts;
    const Motion m = sampler.sample_postures(a.count, counts, a.threads);
    SampleEvaluation e;
    e.name = std::string(to_string(method));
    e.postures = m.frame_count;
    int inside = 0, inside_held = 0, hit = 0;
    KinematicsWorkspace<double> ws;
    std::vector<double> features;
    for (int f = 0; f < m.frame_count; ++f) {
      forward_kinematics(sampler.skeleton(), m.frame(f).data(), ws);
      const PostureVerdict v = judge_train.judge_positions(ws.world_position.data());
      const PostureVerdict w = judge_held.judge_positions(ws.world_position.data());
      inside += v.outside.empty() && !v.degenerate;
      inside_held += w.outside.empty() && !w.degenerate;
      hit += v.intersection.has_value();
    }
    feat.motion_features(m, 0, 1, features);
    e.inside_share = static_cast<double>(inside) / std::max(1, m.frame_count);
    e.inside_share_heldout = static_cast<double>(inside_held) / std::max(1, m.frame_count);
    e.self_intersection = static_cast<double>(hit) / std::max(1, m.frame_count);
    e.median_nearest = median(nearest_distances(features, reference, nj, a.threads));
    e.diversity = mean_pairwise_distance(features, nj);
    rows.push_back(e);
    if (!a.filmstrips.empty()) {
      std::filesystem::create_directories(a.filmstrips);
      FilmstripOptions fo;
      fo.views = {FilmstripView::Front};
      for (int f = 0; f < std::min(20, m.frame_count); ++f) fo.frames.push_back(f);
      fo.figure_height_px = 90;
      fo.title = fmt::format("{}: 20 postures, method {} (seed {})", a.label.empty() ? profile : a.label, e.name, a.seed);
      const std::string file = (std::filesystem::path(a.filmstrips) /
                                fmt::format("sample-{}-{}.svg", a.label.empty() ? profile : a.label, e.name))
                                   .string();
      write_output(file, draw_filmstrip(sampler.skeleton(), m, fo).svg);
    }
  }
  if (!a.training.empty()) {
    RealSet train = read_real(a.training, a.step, model, heldout, judge_train.up(), profile);
    if (train.postures > 0) {
      const std::vector<double> q = evenly(train.features, nj, a.count);
      SampleEvaluation e;
      e.name = "real (training people)";
      e.postures = train.postures;
      e.inside_share = static_cast<double>(train.inside) / train.postures;
      e.inside_share_heldout = static_cast<double>(train.inside_heldout) / train.postures;
      e.self_intersection = static_cast<double>(train.intersecting) / train.postures;
      e.median_nearest = median(nearest_distances(q, reference, nj, a.threads));
      e.diversity = mean_pairwise_distance(q, nj);
      rows.push_back(e);
    }
  }
  std::string md = fmt::format(
      "{} ({}), {} postures per method, seed {}; nearest real: {} postures of held-out people ({} files)\n\n"
      "| method | postures | inside (sampler's model) | inside (held-out model) | median nearest real (H) | diversity (H) | "
      "self-intersecting |\n|---|---:|---:|---:|---:|---:|---:|\n",
      a.skeleton.back(), profile, a.count, a.seed, reference.size() / (3 * static_cast<std::size_t>(nj)), held.files);
  auto& jr = j["methods"] = nlohmann::json::array();
  for (const auto& e : rows) {
    md += fmt::format("| {} | {} | {:.1f}% | {:.1f}% | {:.4f} | {:.4f} | {:.2f}% |\n", e.name, e.postures, 100 * e.inside_share,
                      100 * e.inside_share_heldout, e.median_nearest, e.diversity, 100 * e.self_intersection);
    jr.push_back({{"method", e.name},
                  {"postures", e.postures},
                  {"inside_share", e.inside_share},
                  {"inside_share_heldout", e.inside_share_heldout},
                  {"median_nearest_real_H", e.median_nearest},
                  {"diversity_H", e.diversity},
                  {"self_intersection_share", e.self_intersection}});
  }
  if (!a.json.empty()) write_output(a.json, json_text(j) + "\n");
  write_output(a.output, md);
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "How natural sampled postures are, per method (vt, box, uniform), on one rig: the share of postures with every "
      "joint inside the regions of the sampler's model and of a model learned from other people, the median distance "
      "from a posture to its nearest real posture of held-out people (canonical joints, root- and heading-aligned, "
      "over the body height H, mean over joints) against the same for real postures of the training people, "
      "diversity (mean pairwise distance) and the self-intersection rate. Exit codes: 0 done, 1 a bad input or "
      "another error, 2 bad usage.");
  auto a = std::make_shared<EvalArgs>();
  app.add_option("--skeleton", a->skeleton, "the rig to sample: FILE.bvh or SKELETON.asf MOTION.amc")->required()->expected(1, 2);
  app.add_option("--model", a->model, "the sampler's region model")->required();
  app.add_option("--heldout-model", a->heldout_model, "a region model learned from people the sampler's model did not see")->required();
  app.add_option("--heldout", a->heldout, "real motions of held-out people on the same rig (files, folders, @lists)")->required();
  app.add_option("--training", a->training, "real motions of the training people on the same rig (the real baseline)");
  app.add_option("--box-train", a->box_train, "motions on the same rig whose channel ranges make the box baseline");
  app.add_option("--asf-limits", a->asf_limits, "the box baseline from this ASF's joint limits instead of --box-train");
  app.add_option("--count", a->count, "postures per method")->default_val(1000)->check(CLI::Range(2, 1000000));
  app.add_option("--seed", a->seed, "random seed")->default_val(1);
  app.add_option("--step", a->step, "every step-th frame of the real motions")->default_val(4)->check(CLI::Range(1, 1000));
  app.add_option("--max-real", a->max_real, "at most this many held-out postures as the reference")->default_val(20000)->check(CLI::Range(1, 10000000));
  app.add_option("--threads", a->threads, "threads")->default_val(1)->check(CLI::Range(1, 1024));
  app.add_option("--filmstrips", a->filmstrips, "folder for SVG filmstrips of 20 postures per method");
  app.add_option("--label", a->label, "name of the rig in filmstrip titles and file names");
  app.add_option("--json", a->json, "JSON results");
  app.add_option("-o,--output", a->output, "Markdown table (default: standard output)");
  app.add_option("--density-power", a->power, "vt draws cells by smoothed count^P (1: the learned density)")->default_val(1.0)->check(number_in(0.1, 10.0));
  run = [=] { return run_eval(*a); };
}
Register reg("sample-eval", setup);

}  // namespace
}  // namespace vtmotion::cli
