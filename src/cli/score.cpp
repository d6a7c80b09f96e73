// vtmotion score SOURCE OUTPUT [--target T] [--json] [--time-offset auto|SECONDS] [--model M] [--model2 M2]:
// retargeting quality of OUTPUT against SOURCE, measured from the two files only (DOMAIN.md section 6).
#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <optional>

#include "cli/common.hpp"
#include "cli/region_options.hpp"
#include "vtmotion/metrics.hpp"

namespace vtmotion::cli {
namespace {

struct ScoreArgs {
  std::vector<std::string> files;
  std::string target;
  bool json = false;
  std::string time_offset = "auto";
  std::string model, model2;
  bool no_model = false;
  std::string source_profile, output_profile;
  std::string root_offset = "auto";
  std::string heading = "quarter";
};

bool has_extension(const std::string& s, const char* ext) {
  const std::string e = std::filesystem::path(s).extension().string();
  if (e.size() != std::strlen(ext)) return false;
  for (std::size_t i = 0; i < e.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(e[i])) != ext[i]) return false;
  return true;
}

// SOURCE and OUTPUT are each a BVH file or an .asf and an .amc next to each other.
std::pair<std::vector<std::string>, std::vector<std::string>> split_motions(const std::vector<std::string>& files) {
  std::vector<std::vector<std::string>> motions;
  for (std::size_t i = 0; i < files.size();) {
    const bool pair = i + 1 < files.size() && ((has_extension(files[i], ".asf") && has_extension(files[i + 1], ".amc")) ||
                                               (has_extension(files[i], ".amc") && has_extension(files[i + 1], ".asf")));
    motions.push_back(pair ? std::vector<std::string>{files[i], files[i + 1]} : std::vector<std::string>{files[i]});
    i += pair ? 2 : 1;
  }
  if (motions.size() != 2) return {};
  return {motions[0], motions[1]};
}

std::string value(double v, int decimals) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "-"; }

void print_table(const ScoreResult& r) {
  auto file_line = [](const char* what, const MotionSummary& m) {
    return fmt::format("{:<7} {}: {} frames at {:.1f} fps{}, profile {}, up {}, L {:.4g}, H {:.4g}{}\n", what, m.file,
                       m.frames, 1.0 / m.frame_time, m.first_frame == 0 ? "" : m.first_frame == 1 ? " (frame 0: added T-pose, left out)" : fmt::format(" (frames 0 to {}: added rest frames, left out)", m.first_frame - 1),
                       m.profile.empty() ? "none" : m.profile, m.up_axis, m.leg_length, m.height,
                       m.root_offset_added ? ", root read as OFFSET + channels" : "");
  };
  std::cout << file_line("source", r.source) << file_line("output", r.output);
  std::cout << fmt::format(
      "time:   output frame k = source at k * {:.6g} s {} {:.6g} s ({}); {} frames compared from output frame {}\n",
      r.output.frame_time, r.time_offset < 0 ? "-" : "+", std::abs(r.time_offset), r.time_offset_searched ? "searched" : "given",
      r.compared_frames, r.first_output_frame);
  std::cout << fmt::format("heading: output turned by {:.1f} deg about the up axis; residual heading error {} deg (mean over the compared frames)\n\n",
                           r.heading_deg, value(r.heading_error_deg, 2));

  std::cout << fmt::format("{:<34} {:>10} {:>10}   {}\n", "metric", "output", "source", "unit");
  auto row = [](const std::string& name, double out, double src, const char* unit, int dec) {
    std::cout << fmt::format("{:<34} {:>10} {:>10}   {}\n", name, value(out, dec), value(src, dec), unit);
  };
  row("contacts, left foot (share)", kNotMeasured, r.contact_share[0], "of frames", 3);
  row("contacts, right foot (share)", kNotMeasured, r.contact_share[1], "of frames", 3);
  row("plant drift, mean", r.output_plant.drift_mean, r.source_plant.drift_mean, "L", 4);
  row("plant drift, max", r.output_plant.drift_max, r.source_plant.drift_max, "L", 4);
  row("foot sliding, mean", r.output_plant.sliding_mean, r.source_plant.sliding_mean, "H/s", 4);
  row("foot sliding, p95", r.output_plant.sliding_p95, r.source_plant.sliding_p95, "H/s", 4);
  row("floor penetration, mean", r.penetration_mean, kNotMeasured, "H", 4);
  row("floor penetration, max", r.penetration_max, kNotMeasured, "H", 4);
  row("floor offset (toes)", r.floor_offset, kNotMeasured, "H", 4);
  row("floor offset (lowest points)", r.floor_offset_sole, kNotMeasured, "H", 4);
  row("hands error, mean", r.hands_error_mean, kNotMeasured, "H", 4);
  row("hands error, max", r.hands_error_max, kNotMeasured, "H", 4);
  row("head error, mean", r.head_error_mean, kNotMeasured, "H", 4);
  row("head error, max", r.head_error_max, kNotMeasured, "H", 4);
  row("bone-length error, max", r.bone_length_error, kNotMeasured, "H", 6);
  for (const auto& p : r.pose) {
    row("pose fidelity, " + p.group + ", mean", p.mean_deg, kNotMeasured, "deg", 2);
    row("pose fidelity, " + p.group + ", p95", p.p95_deg, kNotMeasured, "deg", 2);
  }
  for (const auto& o : r.outside) {
    row("outside share (" + o.model + ")", o.output_share, o.source_share, "of joint-frames", 4);
    row("newly outside (" + o.model + ")", o.newly_outside_share, kNotMeasured, "of joint-frames", 4);
  }
  row("jerk", r.jerk_output, r.jerk_source, "H/s^3", 1);
  row("jerk ratio (output / source)", r.jerk_ratio, kNotMeasured, "", 3);
  if (!r.notes.empty()) {
    std::cout << "\n";
    for (const auto& n : r.notes) std::cout << "note: " << n << "\n";
  }
}

// A finite number of seconds, else nullopt.
std::optional<double> parse_seconds(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

RootOffsetReading root_offset_reading(const std::string& s) {
  if (s == "replace") return RootOffsetReading::replace;
  if (s == "add") return RootOffsetReading::add;
  return RootOffsetReading::automatic;
}

int run_score(const ScoreArgs& a) {
  const auto [source, output] = split_motions(a.files);
  if (source.empty()) {
    std::cerr << "error: give two motions, SOURCE OUTPUT, each a BVH file or SKELETON.asf MOTION.amc\n";
    return 2;
  }
  ScoreOptions opt;
  RigProfile sp_storage, op_storage;
  opt.source.profile = resolve_profile(a.source_profile, sp_storage);
  opt.output.profile = resolve_profile(a.output_profile, op_storage);
  opt.source.root_offset = opt.output.root_offset = root_offset_reading(a.root_offset);
  if (a.time_offset != "auto") opt.time_offset = *parse_seconds(a.time_offset);
  opt.heading = a.heading == "exact" ? HeadingAlignment::exact : HeadingAlignment::quarter_turns;
  std::optional<MotionFile> target;
  if (!a.target.empty()) {
    target = read_bvh(a.target);
    opt.target = &target->skeleton;
  }
  std::optional<RegionModel> model, model2;
  if (!a.no_model) {
    std::string used;
    model = load_model_or_default(a.model, &used);
    opt.model = &*model;
    opt.model_name = a.model.empty() ? "shipped" : used;
  }
  if (!a.model2.empty()) {
    model2 = read_region_model(a.model2);
    opt.model2 = &*model2;
    opt.model2_name = a.model2;
  }
  const MeasuredMotion s = read_measured_motion(source, opt.source);
  const MeasuredMotion o = read_measured_motion(output, opt.output);
  for (const auto* m : {&s, &o})
    for (const auto& w : m->file.warnings) std::cerr << ParseError(w.where, w.message).what() << " (warning)\n";
  const ScoreResult r = score_motion(s, o, opt);
  for (const auto& w : r.warnings) std::cerr << "warning: " << w << "\n";
  if (a.json) std::cout << score_json(r) << "\n";
  else print_table(r);
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "Score a retarget: OUTPUT against SOURCE, measured from the two files only (DOMAIN.md section 6). "
      "Contacts are found on the source (5th-percentile floor of each foot joint type, 0.05 H high, 0.2 H/s); "
      "the output is judged during them: plant drift (L), foot sliding (H/s), floor penetration and offset (H, "
      "against the source floor scaled by the leg-length ratio), hands and head against scaled goals (H), bone "
      "lengths (H), pose fidelity per bone group (degrees), outside share and newly outside with the region "
      "models, jerk ratio. L is a file's rest thigh + shin, H its rest bone lengths ankle -> hips -> head. Output "
      "frame k is compared with the source at k times the output's frame time plus an offset (searched over "
      "+-0.25 s unless given); an added T-pose frame 0 is left out; the up axis is aligned, and the heading at the "
      "first compared frame by the nearest quarter turn (--heading exact: exactly), the residual heading error "
      "reported. Warnings (standard error and the JSON's \"warnings\"): the best offset at the edge of its "
      "window, a limbs' pose error above 18 degrees (not the same motion), an input that is not a humanoid.");
  auto a = std::make_shared<ScoreArgs>();
  app.add_option("SOURCE OUTPUT", a->files, "the source and the output, each a BVH file or SKELETON.asf MOTION.amc")
      ->required()
      ->expected(2, 4);
  app.add_option("--target", a->target, "BVH whose offsets the output must carry (bone-length error); default: the output's own");
  app.add_flag("--json", a->json, "print JSON instead of a table");
  app.add_option("--time-offset", a->time_offset, "auto (search +-0.25 s) or seconds added to the output's frame times")
      ->default_val("auto")
      ->check([](const std::string& t) {
        return t == "auto" || parse_seconds(t) ? std::string() : "auto or a number of seconds, got \"" + t + "\"";
      });
  app.add_option("--model", a->model, "region model for the outside share (default: the shipped model; env VTMOTION_MODEL)");
  app.add_option("--model2", a->model2, "a second region model (for example learned from other subjects)");
  app.add_flag("--no-model", a->no_model, "do not measure the outside share");
  app.add_option("--heading", a->heading,
                 "quarter (default: the output's heading turned by the nearest multiple of 90 degrees, so a real "
                 "turn shows) or exact (turned exactly onto the source's at the first compared frame)")
      ->default_val("quarter")
      ->check(CLI::IsMember({"quarter", "exact"}));
  app.add_option("--source-profile", a->source_profile, "rig profile of the source (name or JSON file; default: detected)");
  app.add_option("--output-profile", a->output_profile, "rig profile of the output (name or JSON file; default: detected)");
  app.add_option("--root-offset", a->root_offset,
                 "how root position channels combine with the root OFFSET: replace (BVH), add (iClone's CC_Base_Hip "
                 "files), auto (add when the root OFFSET lies along the up axis and adding brings the feet to the "
                 "origin's level)")
      ->default_val("auto")
      ->check(CLI::IsMember({"auto", "replace", "add"}));
  run = [=] { return run_score(*a); };
}
Register reg("score", setup);

}  // namespace
}  // namespace vtmotion::cli
