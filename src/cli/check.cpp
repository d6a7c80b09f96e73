// vtmotion check MOTION [--model MODEL] [--json] [--fail-outside] [--worst N]: how much of a motion lies
// outside the feasible regions of a model.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "cli/region_options.hpp"
#include "vtmotion/check.hpp"

namespace vtmotion::cli {
namespace {

constexpr int kExitOutside = 3;

struct CheckArgs {
  std::vector<std::string> inputs;
  std::string model;
  std::string table;
  bool json = false;
  bool fail_outside = false;
  int worst = 5;
  std::string profile;
  double mass = 0.995;
  double smoothing = 2.0;
};

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

int run_check(const CheckArgs& a) {
  std::string model_path;
  const RegionModel model = load_model_or_default(a.model, &model_path, a.table);
  const MotionFile motion = load_motion(a.inputs);
  RigProfile storage;
  CheckOptions opt;
  opt.worst = a.worst;
  opt.region.mass = a.mass;
  opt.region.smoothing_deg = a.smoothing;
  opt.profile = resolve_profile(a.profile, storage);
  const CheckResult r = check_motion(motion, model, opt);
  bool any_outside = r.frames_outside > 0;
  if (a.json) {
    nlohmann::json j;
    j["file"] = motion.source;
    j["model"] = model_path;
    j["profile"] = r.profile;
    j["calibration"] = r.calibration;
    j["frames"] = r.frames;
    auto& joints = j["joints"] = nlohmann::json::array();
    for (const auto& jc : r.joints) {
      nlohmann::json o;
      o["joint"] = jc.joint;
      o["rig_joint"] = jc.rig_joint;
      o["frames"] = jc.frames;
      o["outside_frames"] = jc.outside_frames;
      o["undefined_frames"] = jc.undefined_frames;
      o["zeta_only_frames"] = jc.zeta_only_frames;
      o["outside_share"] = jc.outside_share;
      o["max_distance_deg"] = number_or_null(jc.max_distance_deg);
      auto& w = o["worst"] = nlohmann::json::array();
      for (const auto& f : jc.worst)
        w.push_back({{"frame", f.frame}, {"zeta", number_or_null(f.zeta_deg)}, {"omega", number_or_null(f.omega_deg)},
                     {"distance_deg", number_or_null(f.distance_deg)}});
      joints.push_back(std::move(o));
    }
    j["frames_outside"] = r.frames_outside;
    j["whole_body_outside_share"] = r.whole_body_outside_share;
    j["not_checked"] = r.not_checked;
    j["not_checked_reasons"] = r.not_checked_reasons;
    j["paper_joints_checked"] = r.paper_joints_checked;
    j["paper_joints_in_model"] = r.paper_joints_in_model;
    j["whole_body_partial"] = r.partial();
    std::cout << json_text(j) << "\n";
  } else {
    std::cout << fmt::format("{}: {} frames, profile {}, model {}\ncalibration: {}\n\n", motion.source, r.frames,
                             r.profile.empty() ? "none" : r.profile, model_path, r.calibration);
    std::size_t w = 5, rw = 9;
    for (const auto& jc : r.joints) {
      w = std::max(w, jc.joint.size());
      rw = std::max(rw, jc.rig_joint.size());
    }
    std::cout << fmt::format("{:<{}}  {:<{}}  {:>8}  {:>8}  {:>9}  {}\n", "joint", w, "rig joint", rw, "outside", "share",
                             "max (deg)", "worst frames (frame: distance deg)");
    for (const auto& jc : r.joints) {
      std::string worst;
      for (const auto& f : jc.worst) worst += fmt::format("{}{}: {:.1f}", worst.empty() ? "" : ", ", f.frame, f.distance_deg);
      if (jc.undefined_frames > 0) worst += fmt::format("{}({} undefined)", worst.empty() ? "" : " ", jc.undefined_frames);
      if (jc.zeta_only_frames > 0)
        worst += fmt::format("{}({} judged on zeta alone: torsion undefined)", worst.empty() ? "" : " ", jc.zeta_only_frames);
      std::cout << fmt::format("{:<{}}  {:<{}}  {:>8}  {:>7.2f}%  {:>9.1f}  {}\n", jc.joint, w, jc.rig_joint, rw,
                               jc.outside_frames, 100.0 * jc.outside_share, jc.max_distance_deg, worst);
    }
    std::cout << fmt::format("\nwhole body{}: {} of {} frames ({:.2f}%) have a joint outside its region\n",
                             r.partial() ? fmt::format(" (PARTIAL: {} of {} paper joints checked)", r.paper_joints_checked,
                                                       r.paper_joints_in_model)
                                         : std::string(),
                             r.frames_outside, r.frames, 100.0 * r.whole_body_outside_share);
    for (std::size_t i = 0; i < r.not_checked.size(); ++i)
      std::cout << fmt::format("not checked: {} ({})\n", r.not_checked[i], r.not_checked_reasons[i]);
  }
  return a.fail_outside && any_outside ? kExitOutside : 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "Check a motion against the feasible regions of a region model: per joint the share of frames outside "
      "its region and the worst frames with their angular distance to the region; the whole-body share of "
      "frames with any joint outside. Other rigs are checked through canonical joint names. Exit codes: 0 done, "
      "3 with --fail-outside when any frame has a joint outside, 1 a bad input file or another error, 2 bad usage.");
  auto a = std::make_shared<CheckArgs>();
  add_motion_argument(app, "MOTION", a->inputs);
  app.add_option("--model", a->model, "region model (default: the shipped model, see constraints/README.md; env VTMOTION_MODEL)");
  add_model_table_option(app, a->table);
  app.add_flag("--json", a->json,
               "print JSON {joints:[{joint, frames, outside_share, worst:[{frame, zeta, omega, distance_deg}]}], "
               "whole_body_outside_share}");
  app.add_flag("--fail-outside", a->fail_outside, "exit with code 3 when any frame has a joint outside its region");
  app.add_option("--worst", a->worst, "worst frames listed per joint")->default_val(5)->check(non_negative());
  app.add_option("--profile", a->profile, "rig profile name or profile JSON file (default: the best built-in)");
  app.add_option("--mass", a->mass, "share of the smoothed mass a region keeps")->default_val(0.995)->check(number_in(1e-9, 1.0));
  app.add_option("--smoothing", a->smoothing, "Gaussian smoothing on the sphere, degrees (0 = none)")->default_val(2.0)->check(number_in(0.0, 45.0));
  run = [=] { return run_check(*a); };
}
Register reg("check", setup);

}  // namespace
}  // namespace vtmotion::cli
