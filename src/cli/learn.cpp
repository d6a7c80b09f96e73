// vtmotion learn INPUTS... -o MODEL: learn (zeta, omega) histograms per joint from motion files.
#include <fmt/format.h>

#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "cli/region_options.hpp"
#include "vtmotion/learn.hpp"

namespace vtmotion::cli {
namespace {

struct LearnArgs {
  std::vector<std::string> inputs;
  std::string output;
  double bin = 2.0;
  int threads = 0;
  std::string shard;
  std::string profile;
  bool all_joints = false;
  std::string table = "conditioned";
  bool raw = false;
  bool no_tolerance = false;
  ToleranceFitOptions tolerance;
  bool json = false;
};

int run_learn(const LearnArgs& a) {
  std::pair<int, int> shard{1, 1};
  if (!a.shard.empty()) {
    try {
      shard = parse_shard(a.shard);
    } catch (const Error& e) {
      throw UsageError(std::string("--shard: ") + e.what());
    }
  }
  try {  // the bin size, and the model's size with the paper's joints, before reading anything
    check_model_size(a.bin, paper_joint_order().size());
  } catch (const Error& e) {
    throw UsageError("--bin " + fmt::format("{:g}", a.bin) + ": " + e.what());
  }
  std::vector<MotionInput> inputs = collect_motion_inputs(a.inputs);
  if (!a.shard.empty()) inputs = shard_inputs(inputs, shard.first, shard.second);
  if (inputs.empty()) throw Error("no motion files found (BVH, or AMC with its ASF)");
  {
    std::vector<std::string> read;  // the arguments (@lists) and every file they name
    for (const auto& s : a.inputs) read.push_back(!s.empty() && s[0] == '@' ? s.substr(1) : s);
    for (const auto& in : inputs) {
      read.push_back(in.motion.string());
      if (!in.skeleton.empty()) read.push_back(in.skeleton.string());
    }
    refuse_output_over_inputs(a.output, read);
  }
  RigProfile profile_storage;
  LearnOptions opt;
  opt.bin_deg = a.bin;
  opt.threads = a.threads;
  opt.all_joints = a.all_joints;
  opt.table = *parse_reference_table(a.table);
  opt.rest_calibration = !a.raw;
  opt.fit_tolerance = !a.no_tolerance;
  opt.tolerance = a.tolerance;
  opt.profile = resolve_profile(a.profile, profile_storage);
  Progress progress("learn", static_cast<long long>(inputs.size()));
  const bool terminal = stderr_is_terminal();
  opt.on_file = [&](const LearnFileReport& r) {
    if (!r.ok) {
      if (terminal) std::cerr << "\r\033[K";
      // Parse errors start with the file's name already; others get it in front.
      if (r.error.rfind(r.input, 0) == 0) std::cerr << "skipped " << r.error << "\n";
      else std::cerr << "skipped " << r.input << ": " << r.error << "\n";
    }
    progress.update(static_cast<long long>(r.done));
  };
  const LearnResult result = learn_regions(inputs, opt);
  progress.finish();  // the summary starts on a line of its own
  if (result.files_ok == 0) throw Error(fmt::format("none of the {} files could be learned", inputs.size()));
  write_region_model(result.model, a.output);
  if (a.json) {
    nlohmann::json j;
    j["model"] = a.output;
    j["files_ok"] = result.files_ok;
    j["files_failed"] = result.files_failed;
    j["frames"] = result.frames;
    j["calibration"] = result.model.calibration;
    j["table"] = a.table;
    j["profile"] = result.model.profile;
    j["subjects"] = result.subjects;
    j["tolerance"] = nlohmann::json::object();
    for (const auto& h : result.model.joints)
      if (opt.fit_tolerance) j["tolerance"][h.joint] = {{"zeta_deg", h.tolerance.zeta_deg}, {"omega_deg", h.tolerance.omega_deg}};
    j["joints"] = nlohmann::json::array();
    for (const auto& h : result.model.joints) j["joints"].push_back(h.joint);
    auto& f = j["failures"] = nlohmann::json::array();
    for (const auto& r : result.failures) f.push_back({{"file", r.input}, {"error", r.error}});
    std::cout << json_text(j) << "\n";
  } else {
    std::cout << fmt::format("learned {} files ({} frames), {} failed, {} joints, table {}, profile {}, calibration {}, {} -> {}\n",
                             result.files_ok, result.frames, result.files_failed, result.model.joints.size(), a.table,
                             result.model.profile, result.model.calibration.empty() ? "none (raw)" : result.model.calibration,
                             opt.fit_tolerance ? fmt::format("tolerance fitted on {} subjects", result.subjects.size())
                                               : std::string("no tolerance"),
                             a.output);
  }
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "Learn per-joint (zeta, omega) histograms from motion files into a region model (JSON, see "
      "constraints/README.md). Inputs: BVH files, AMC files (paired with SUBJECT.asf beside them), folders "
      "(searched recursively) or @LIST files (one path per line). Files that fail are reported and skipped; "
      "exit 1 when none could be learned.");
  auto a = std::make_shared<LearnArgs>();
  app.add_option("INPUTS", a->inputs, "files, folders or @list.txt")->required();
  app.add_option("-o,--output", a->output, "the model file to write")->required();
  app.add_option("--bin", a->bin, "cell size in degrees (must divide 180)")->default_val(2.0);
  app.add_option("--threads", a->threads, "worker threads (0 = all cores)")->default_val(0);
  app.add_option("--shard", a->shard, "learn only shard K of N: files i (0-based, sorted by path) with i % N == K-1");
  app.add_option("--profile", a->profile, "rig profile name (cmu-mb, mixamo, ...) or profile JSON file (default: best built-in per file)");
  app.add_flag("--all-joints", a->all_joints, "also learn joints outside the paper's 18 (for models of one rig)");
  app.add_option("--table", a->table,
                 "reference frames: conditioned (default: Table I with well-conditioned frames, the same verdict on "
                 "every rig) or paper (the paper's Table I as printed)")
      ->check(CLI::IsMember({"conditioned", "paper"}));
  app.add_flag("--raw", a->raw,
               "learn Table I's angles as they are (the paper's), without the rest-pose calibration that lets "
               "other rigs be checked against the model");
  app.add_flag("--no-tolerance", a->no_tolerance,
               "do not fit the regions' tolerances (leave-one-subject-out over the people of the inputs, by file-name "
               "prefix); the regions are then the paper's highest-density cells alone (a format-1 model)");
  app.add_option("--tolerance-share", a->tolerance.share,
                 "share of a held-out person's joint-frames the fitted tolerance must hold")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 1.0));
  app.add_option("--tolerance-people", a->tolerance.subject_share, "share of the held-out people that must reach it")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 1.0));
  app.add_flag("--json", a->json, "print the summary as JSON");
  run = [=] { return run_learn(*a); };
}
Register reg("learn", setup);

}  // namespace
}  // namespace vtmotion::cli
