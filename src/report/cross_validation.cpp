// Leave-one-subject-out cross-validation of feasible regions (validate.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "report/number_text.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/validate.hpp"

namespace vtmotion {

namespace {

constexpr double kDeg = 180.0 / M_PI;

using report_detail::fixed;
inline std::string pct(double share, int decimals = 2) { return report_detail::percent(share, decimals); }

bool is_walk(const MotionInput& in, const std::vector<std::string>& walks) {
  const std::string stem = in.motion.stem().string();
  return std::find(walks.begin(), walks.end(), stem) != walks.end();
}

// Adds a check to the tallies; returns the motion's summary.
MotionCheckSummary tally_check(const CheckResult& check, const std::string& file, bool walk,
                               const std::vector<std::string>& joints, InsideTally* body,
                               std::vector<InsideTally>* per_joint) {
  MotionCheckSummary s;
  s.file = file;
  s.walk = walk;
  s.tally.files = 1;
  s.tally.frames = static_cast<std::uint64_t>(check.frames);
  s.tally.frames_inside = static_cast<std::uint64_t>(check.frames - check.frames_outside);
  for (const JointCheck& jc : check.joints) {
    const std::uint64_t defined = static_cast<std::uint64_t>(jc.frames - jc.undefined_frames);
    const std::uint64_t inside = defined - static_cast<std::uint64_t>(jc.outside_frames);
    s.tally.joint_frames += defined;
    s.tally.joint_inside += inside;
    if (per_joint) {
      const auto it = std::find(joints.begin(), joints.end(), jc.joint);
      if (it != joints.end()) {
        InsideTally& t = (*per_joint)[static_cast<std::size_t>(it - joints.begin())];
        t.joint_frames += defined;
        t.joint_inside += inside;
      }
    }
    if (jc.outside_frames > 0 && jc.outside_share > s.worst_joint_outside_share) {
      s.worst_joint = jc.joint;
      s.worst_joint_outside_share = jc.outside_share;
      s.worst_joint_max_distance_deg = jc.max_distance_deg;
    }
  }
  if (body) {
    body->files += 1;
    body->frames += s.tally.frames;
    body->frames_inside += s.tally.frames_inside;
    body->joint_frames += s.tally.joint_frames;
    body->joint_inside += s.tally.joint_inside;
  }
  return s;
}

RegionModel merged(const std::vector<RegionModel>& models, std::size_t skip) {
  RegionModel out(models.front().bin_deg());
  for (std::size_t i = 0; i < models.size(); ++i)
    if (i != skip) out.merge(models[i]);
  sort_model_joints(out);
  return out;
}

}  // namespace

const std::vector<std::string>& cmu_walk_trials() {
  static const std::vector<std::string> walks = [] {
    std::vector<std::string> w = {"02_01", "02_02", "05_01", "06_01", "10_04", "26_01", "27_01", "29_01",
                                  "32_01", "32_02", "49_01", "03_01", "03_02", "16_15", "16_16", "16_21",
                                  "16_22", "16_31", "16_32", "16_47", "16_58"};
    char buf[8];
    for (int t = 1; t <= 12; ++t) {
      std::snprintf(buf, sizeof buf, "07_%02d", t);
      w.push_back(buf);
    }
    for (int t = 1; t <= 11; ++t) {
      std::snprintf(buf, sizeof buf, "08_%02d", t);
      w.push_back(buf);
    }
    std::sort(w.begin(), w.end());
    return w;
  }();
  return walks;
}

MotionFile random_euler_postures(const Skeleton& skeleton, int count, std::uint64_t seed) {
  if (count < 0) throw Error("the number of random postures must be >= 0");
  MotionFile random;
  random.skeleton = skeleton;
  const Skeleton& sk = random.skeleton;
  Motion& mo = random.motion;
  mo.frame_count = count;
  mo.channel_count = sk.channel_count();
  mo.values.assign(static_cast<size_t>(mo.frame_count) * mo.channel_count, 0.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-180.0, 180.0);
  for (int f = 0; f < mo.frame_count; ++f) {
    double* row = mo.frame(f).data();
    for (int i = 0; i < sk.joint_count(); ++i) {
      const Joint& j = sk.joint(i);
      const JointLayout& l = sk.layout(i);
      if (j.parent < 0) continue;  // root fixed
      for (int k = 0; k < l.rotation_count; ++k) row[l.rotation_channel[k]] = angle(rng);
      for (int a = 0; a < 3; ++a)
        if (l.position_channel[a] >= 0) row[l.position_channel[a]] = j.offset[a];
    }
  }
  random.source = "random postures";
  return random;
}

CrossValidationReport cross_validate_subjects(const std::vector<MotionInput>& inputs, const CrossValidationOptions& options) {
  CrossValidationReport report;
  report.options = options;
  report.options.extra.clear();
  // One model per person (learned once; a fold merges the others).
  LearnOptions learn;
  learn.bin_deg = options.bin_deg;
  learn.threads = options.threads;
  learn.fit_tolerance = false;
  learn.table = options.table;
  LearnResult all = learn_regions(inputs, learn);
  for (const auto& f : all.failures) report.failures.push_back(f.input + ": " + f.error);
  if (all.subjects.size() < 2) throw Error("leave-one-subject-out needs at least two subjects that could be learned");
  report.all_files = all.files_ok;
  report.all_frames = all.frames;
  for (const auto& h : all.model.joints) report.joints.push_back(h.joint);
  const bool tolerance = options.region.tolerance;

  CheckOptions check_options;
  check_options.region = options.region;
  check_options.worst = 0;
  for (std::size_t s = 0; s < all.subjects.size(); ++s) {
    SubjectFold fold;
    fold.subject = all.subjects[s];
    RegionModel model = merged(all.subject_models, s);
    model.calibration = all.model.calibration;
    if (tolerance) {
      std::vector<RegionModel> others;
      std::vector<std::string> names;
      for (std::size_t i = 0; i < all.subjects.size(); ++i)
        if (i != s) {
          others.push_back(all.subject_models[i]);
          names.push_back(all.subjects[i]);
        }
      fit_model_tolerances(model, others, names, options.region, options.tolerance);
    }
    for (const auto& h : model.joints) fold.train_frames = std::max(fold.train_frames, h.total());
    const FeasibleRegions regions = build_feasible_regions(model, options.region);
    fold.joint_walks.assign(report.joints.size(), {});
    fold.joint_all.assign(report.joints.size(), {});
    for (const auto& in : inputs) {
      if (motion_subject(in.motion) != fold.subject) {
        ++fold.train_files;
        continue;
      }
      try {
        const MotionFile m = load_motion_input(in);
        const CheckResult check = check_motion(m, model, regions, check_options);
        const bool walk = is_walk(in, options.walks);
        fold.motions.push_back(tally_check(check, in.motion.string(), walk, report.joints, &fold.all, &fold.joint_all));
        if (walk) tally_check(check, in.motion.string(), walk, report.joints, &fold.walks, &fold.joint_walks);
      } catch (const std::exception& e) {
        report.failures.push_back(in.motion.string() + ": " + e.what());
      }
    }
    report.folds.push_back(std::move(fold));
  }

  // The all-subject model: tolerances, spread of the people's means, frame sines, random postures.
  RegionModel model = all.model;
  std::vector<ToleranceFitResult> fits;
  if (tolerance) fits = fit_model_tolerances(model, all.subject_models, all.subjects, options.region, options.tolerance);
  FeasibleRegionOptions core_options = options.region;
  core_options.tolerance = false;
  const FeasibleRegions core_regions = build_feasible_regions(model, core_options);
  const FeasibleRegions regions = build_feasible_regions(model, options.region);
  std::vector<std::vector<double>> sines(model.joints.size());
  for (const auto& in : inputs) {
    try {
      const MotionFile m = load_motion_input(in);
      const HumanoidMapping mapping = map_humanoid(m.skeleton);
      const std::vector<ModelJoint> joints = model_joints_of(m.skeleton, mapping, model);
      const int n = m.skeleton.joint_count();
      const std::vector<Eigen::Vector3d> x =
          world_positions(m.skeleton, m.motion, FrameRange{0, -1, std::max(1, options.sine_stride)});
      const std::size_t frames = x.size() / static_cast<std::size_t>(n);
      for (const ModelJoint& j : joints) {
        const auto it = std::find(report.joints.begin(), report.joints.end(), j.name);
        if (it == report.joints.end()) continue;
        auto& out = sines[static_cast<std::size_t>(it - report.joints.begin())];
        for (std::size_t f = 0; f < frames; ++f) {
          const Eigen::Vector3d* p = x.data() + f * n;
          const Eigen::Vector3d b1 = p[j.refs.refs[1]] - p[j.refs.refs[2]], b2 = p[j.refs.refs[0]] - p[j.refs.refs[1]];
          const double d = b1.norm() * b2.norm();
          if (d > 0.0) out.push_back(b1.cross(b2).norm() / d);
        }
      }
    } catch (const std::exception&) {
      // reported by the folds already
    }
  }
  std::optional<MotionFile> random;
  if (options.random_postures > 0) {
    // The skeleton of the first BVH input (the MotionBuilder CMU rig when cmu-mb is given), else the first.
    const auto bvh = std::find_if(inputs.begin(), inputs.end(), [](const MotionInput& in) { return in.skeleton.empty(); });
    const MotionInput& pick = bvh != inputs.end() ? *bvh : inputs.front();
    const MotionFile first = load_motion_input(pick);
    report.random_skeleton = pick.motion.string();
    random = random_euler_postures(first.skeleton, options.random_postures, options.seed);
  }
  std::vector<double> random_core(model.joints.size(), 0.0), random_widened(model.joints.size(), 0.0);
  if (random) {
    for (int pass = 0; pass < 2; ++pass) {
      CheckOptions random_options = check_options;
      random_options.humanoid_test = false;  // random frames are no posture; the skeleton is a tested input's
      const CheckResult c = check_motion(*random, model, pass == 0 ? core_regions : regions, random_options);
      for (const JointCheck& jc : c.joints) {
        const auto it = std::find(report.joints.begin(), report.joints.end(), jc.joint);
        const double defined = jc.frames - jc.undefined_frames;
        const double share = defined > 0 ? (defined - jc.outside_frames) / defined : 0.0;
        (pass == 0 ? random_core : random_widened)[static_cast<std::size_t>(it - report.joints.begin())] = share;
      }
      (pass == 0 ? report.random_some_outside_core : report.random_some_outside) = c.whole_body_outside_share;
    }
  }
  for (std::size_t k = 0; k < model.joints.size(); ++k) {
    const JointHistogram& h = model.joints[k];
    JointSpread js;
    js.joint = h.joint;
    auto& sv = sines[k];
    if (!sv.empty()) {
      std::sort(sv.begin(), sv.end());
      js.median_frame_sine = sv[sv.size() / 2];
      js.p05_frame_sine = sv[sv.size() / 20];
    }
    double zsum = 0, zsq = 0, cs = 0, sn = 0;
    int people = 0;
    for (std::size_t s = 0; s < all.subjects.size(); ++s) {
      const JointHistogram* sh = all.subject_models[s].find(h.joint);
      if (!sh || sh->total() == 0) continue;
      double n = 0, z = 0, c = 0, si = 0;
      for (int zi = 0; zi < model.zeta_bins(); ++zi)
        for (int wi = 0; wi < model.omega_bins(); ++wi) {
          const double cnt = static_cast<double>(sh->counts[static_cast<std::size_t>(zi) * model.omega_bins() + wi]);
          if (cnt == 0) continue;
          const double zc = (zi + 0.5) * model.bin_deg(), wc = (wi + 0.5) * model.bin_deg() / kDeg;
          n += cnt;
          z += cnt * zc;
          c += cnt * std::cos(wc);
          si += cnt * std::sin(wc);
        }
      const double mz = z / n;
      double mw = std::atan2(si, c) * kDeg;
      if (mw < 0) mw += 360.0;
      js.subjects.push_back(all.subjects[s]);
      js.mean_zeta_deg.push_back(mz);
      js.mean_omega_deg.push_back(mw);
      js.omega_resultant.push_back(std::hypot(c, si) / n);
      zsum += mz;
      zsq += mz * mz;
      cs += std::cos(mw / kDeg);
      sn += std::sin(mw / kDeg);
      ++people;
    }
    if (people > 1) {
      const double mean = zsum / people;
      js.zeta_spread_deg = std::sqrt(std::max(0.0, (zsq - people * mean * mean) / (people - 1)));
      const double r = std::min(1.0, std::hypot(cs, sn) / people);
      js.omega_spread_deg = r > 0 ? std::sqrt(-2.0 * std::log(r)) * kDeg : 180.0;
    }
    js.tolerance = h.tolerance;
    if (k < fits.size()) {
      js.tolerance_subjects = fits[k].subjects;
      js.tolerance_subjects_reached = fits[k].subjects_reached;
    }
    js.core_share_of_sphere = core_regions.regions[k].share_of_sphere();
    js.share_of_sphere = regions.regions[k].share_of_sphere();
    js.random_inside_core = random_core[k];
    js.random_inside = random_widened[k];
    report.spread.push_back(std::move(js));
  }
  for (const auto& in : options.extra) {
    try {
      const MotionFile m = load_motion_input(in);
      const CheckResult check = check_motion(m, model, regions, check_options);
      report.extra.push_back(tally_check(check, in.motion.string(), is_walk(in, options.walks), report.joints, nullptr, nullptr));
    } catch (const std::exception& e) {
      report.failures.push_back(in.motion.string() + ": " + e.what());
    }
  }
  return report;
}

std::string cross_validation_markdown(const CrossValidationReport& r) {
  std::string s = "# Feasible regions: leave-one-subject-out\n\n";
  const auto& o = r.options;
  s += "- " + std::to_string(r.folds.size()) + " subjects, " + std::to_string(r.all_files) + " files, " +
       std::to_string(r.all_frames) + " frames; for each subject the regions are learned on all the others and that subject is checked\n";
  s += "- regions: " + fixed(o.bin_deg, 3) + "-deg cells, smoothing " + fixed(o.region.smoothing_deg, 2) + " deg, " +
       fixed(100.0 * o.region.mass, 2) + "% of the smoothed mass, " +
       (o.region.tolerance ? "tolerance fitted by leave-one-subject-out on the training subjects (" + pct(o.tolerance.share, 2) +
                                 " of a held-out person's joint-frames, for " + pct(o.tolerance.subject_share, 0) + " of the people)"
                           : std::string("no tolerance (the cores alone)")) +
       "\n\n";
  s += "## Per subject\n\n| subject | walk files | walks: joint-frames inside | walks: frames all inside | all files | all: joint-frames inside | all: frames all inside | worst walk (joint outside) |\n|---|---:|---:|---:|---:|---:|---:|---|\n";
  for (const auto& f : r.folds) {
    const MotionCheckSummary* worst = nullptr;
    for (const auto& m : f.motions)
      if (m.walk && (!worst || m.tally.frame_share() < worst->tally.frame_share())) worst = &m;
    std::string w = "-";
    if (worst)
      w = std::filesystem::path(worst->file).filename().string() + " " + pct(worst->tally.frame_share(), 1) +
          (worst->worst_joint.empty() ? std::string()
                                      : " (" + worst->worst_joint + " " + pct(worst->worst_joint_outside_share, 1) + ", up to " +
                                            fixed(worst->worst_joint_max_distance_deg, 1) + " deg)");
    s += "| " + f.subject + " | " + std::to_string(f.walks.files) + " | " + (f.walks.files ? pct(f.walks.joint_share()) : "-") + " | " +
         (f.walks.files ? pct(f.walks.frame_share()) : "-") + " | " + std::to_string(f.all.files) + " | " + pct(f.all.joint_share()) +
         " | " + pct(f.all.frame_share()) + " | " + w + " |\n";
  }
  // Per joint, pooled over the folds, and the worst subject's walks.
  s += "\n## Per joint (each subject checked against the regions of the others)\n\n| joint | walks inside | worst subject (walks) | all motions inside | worst subject (all) |\n|---|---:|---:|---:|---:|\n";
  for (std::size_t k = 0; k < r.joints.size(); ++k) {
    InsideTally w, a;
    double worst_w = 2, worst_a = 2;
    std::string ww, wa;
    for (const auto& f : r.folds) {
      const InsideTally& jw = f.joint_walks[k];
      const InsideTally& ja = f.joint_all[k];
      w.joint_frames += jw.joint_frames;
      w.joint_inside += jw.joint_inside;
      a.joint_frames += ja.joint_frames;
      a.joint_inside += ja.joint_inside;
      if (jw.joint_frames && jw.joint_share() < worst_w) worst_w = jw.joint_share(), ww = f.subject;
      if (ja.joint_frames && ja.joint_share() < worst_a) worst_a = ja.joint_share(), wa = f.subject;
    }
    s += "| " + r.joints[k] + " | " + pct(w.joint_share()) + " | " + (ww.empty() ? "-" : pct(worst_w) + " (" + ww + ")") + " | " +
         pct(a.joint_share()) + " | " + (wa.empty() ? "-" : pct(worst_a) + " (" + wa + ")") + " |\n";
  }
  s += "\n## Why: frame sine, spread of the people's means, tolerance, share of the sphere (model of all subjects)\n\n"
       "| joint | median frame sine (5th pct.) | mean zeta per subject: std | mean omega per subject: circular std | tolerance zeta / omega | people held | sphere: core / widened | random inside: core / widened |\n|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& j : r.spread) {
    s += "| " + j.joint + " | " + fixed(j.median_frame_sine, 3) + " (" + fixed(j.p05_frame_sine, 3) + ") | " + fixed(j.zeta_spread_deg, 1) +
         " | " + fixed(j.omega_spread_deg, 1) + " | " + fixed(j.tolerance.zeta_deg, 0) + " / " + fixed(j.tolerance.omega_deg, 0) + " | " +
         (j.tolerance_subjects ? std::to_string(j.tolerance_subjects_reached) + " of " + std::to_string(j.tolerance_subjects) : "-") + " | " +
         pct(j.core_share_of_sphere, 1) + " / " + pct(j.share_of_sphere, 1) + " | " +
         (o.random_postures ? pct(j.random_inside_core, 1) + " / " + pct(j.random_inside, 1) : "-") + " |\n";
  }
  if (o.random_postures)
    s += "\nRandom postures (" + std::to_string(o.random_postures) + ", uniform Euler angles, seed " + std::to_string(o.seed) +
         ", skeleton of " + r.random_skeleton + ") with some joint outside: " + pct(r.random_some_outside_core, 2) + " (cores), " +
         pct(r.random_some_outside, 2) + " (widened).\n";
  if (!r.extra.empty()) {
    s += "\n## Other motions against the model of all subjects\n\n| file | frames | joint-frames inside | frames all inside | worst joint |\n|---|---:|---:|---:|---|\n";
    for (const auto& m : r.extra)
      s += "| " + m.file + " | " + std::to_string(m.tally.frames) + " | " + pct(m.tally.joint_share()) + " | " + pct(m.tally.frame_share()) +
           " | " + (m.worst_joint.empty() ? "-" : m.worst_joint + " " + pct(m.worst_joint_outside_share, 1) + ", up to " + fixed(m.worst_joint_max_distance_deg, 1) + " deg") + " |\n";
  }
  s += "\n## Held-out motions\n\n| subject | file | walk | frames | joint-frames inside | frames all inside | worst joint |\n|---|---|---|---:|---:|---:|---|\n";
  for (const auto& f : r.folds)
    for (const auto& m : f.motions)
      s += "| " + f.subject + " | " + std::filesystem::path(m.file).filename().string() + " | " + (m.walk ? "walk" : "") + " | " +
           std::to_string(m.tally.frames) + " | " + pct(m.tally.joint_share()) + " | " + pct(m.tally.frame_share()) + " | " +
           (m.worst_joint.empty() ? "-" : m.worst_joint + " " + pct(m.worst_joint_outside_share, 1) + ", up to " + fixed(m.worst_joint_max_distance_deg, 1) + " deg") + " |\n";
  if (!r.failures.empty()) {
    s += "\nFailed:\n";
    for (const auto& f : r.failures) s += "- " + f + "\n";
  }
  return s;
}

std::string cross_validation_json(const CrossValidationReport& r) {
  using nlohmann::json;
  auto tally = [](const InsideTally& t) {
    return json{{"files", t.files},           {"frames", t.frames},           {"frames_inside", t.frames_inside},
                {"frame_share", t.frame_share()}, {"joint_frames", t.joint_frames}, {"joint_inside", t.joint_inside},
                {"joint_share", t.joint_share()}};
  };
  auto motion = [&](const MotionCheckSummary& m) {
    json o = tally(m.tally);
    o["file"] = m.file;
    o["walk"] = m.walk;
    o["worst_joint"] = m.worst_joint;
    o["worst_joint_outside_share"] = m.worst_joint_outside_share;
    o["worst_joint_max_distance_deg"] = m.worst_joint_max_distance_deg;
    return o;
  };
  json j;
  const auto& o = r.options;
  j["regions"] = {{"bin_deg", o.bin_deg}, {"mass", o.region.mass}, {"smoothing_deg", o.region.smoothing_deg}, {"tolerance", o.region.tolerance}};
  j["tolerance_fit"] = {{"share", o.tolerance.share}, {"subject_share", o.tolerance.subject_share}};
  j["files"] = r.all_files;
  j["frames"] = r.all_frames;
  j["joints"] = r.joints;
  auto& folds = j["subjects"] = json::array();
  for (const auto& f : r.folds) {
    json x;
    x["subject"] = f.subject;
    x["train_files"] = f.train_files;
    x["walks"] = tally(f.walks);
    x["all"] = tally(f.all);
    json pj = json::object();
    for (std::size_t k = 0; k < r.joints.size(); ++k)
      pj[r.joints[k]] = {{"walks_joint_frames", f.joint_walks[k].joint_frames}, {"walks_inside", f.joint_walks[k].joint_inside},
                         {"all_joint_frames", f.joint_all[k].joint_frames}, {"all_inside", f.joint_all[k].joint_inside}};
    x["joints"] = std::move(pj);
    x["motions"] = json::array();
    for (const auto& m : f.motions) x["motions"].push_back(motion(m));
    folds.push_back(std::move(x));
  }
  auto& sp = j["spread"] = json::array();
  for (const auto& s : r.spread) {
    json x = {{"joint", s.joint},
              {"median_frame_sine", s.median_frame_sine},
              {"p05_frame_sine", s.p05_frame_sine},
              {"zeta_spread_deg", s.zeta_spread_deg},
              {"omega_spread_deg", s.omega_spread_deg},
              {"tolerance", {{"zeta_deg", s.tolerance.zeta_deg}, {"omega_deg", s.tolerance.omega_deg}}},
              {"tolerance_subjects", s.tolerance_subjects},
              {"tolerance_subjects_reached", s.tolerance_subjects_reached},
              {"core_share_of_sphere", s.core_share_of_sphere},
              {"share_of_sphere", s.share_of_sphere},
              {"random_inside_core", s.random_inside_core},
              {"random_inside", s.random_inside}};
    json per = json::array();
    for (std::size_t i = 0; i < s.subjects.size(); ++i)
      per.push_back({{"subject", s.subjects[i]}, {"mean_zeta_deg", s.mean_zeta_deg[i]}, {"mean_omega_deg", s.mean_omega_deg[i]},
                     {"omega_resultant", s.omega_resultant[i]}});
    x["subjects"] = std::move(per);
    sp.push_back(std::move(x));
  }
  j["random"] = {{"postures", o.random_postures}, {"seed", o.seed}, {"skeleton", r.random_skeleton},
                 {"some_joint_outside_core", r.random_some_outside_core}, {"some_joint_outside", r.random_some_outside}};
  j["extra"] = json::array();
  for (const auto& m : r.extra) j["extra"].push_back(motion(m));
  j["failures"] = r.failures;
  return j.dump(2) + "\n";
}

}  // namespace vtmotion
