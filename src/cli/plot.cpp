// vtmotion plot [MODEL] -o DIR [--overlay MOTION.bvh] [--joints a,b,...] [--mass 0.995]: one heat map
// per joint (SVG) and an index.html in the paper's order.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "cli/region_options.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/rest_calibration.hpp"
#include "vtmotion/heatmap.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/humanoid_test.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/text.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion::cli {
namespace {

struct PlotArgs {
  std::string model;
  std::string table;
  std::string output;
  std::vector<std::string> overlay;
  std::string profile;  // of the overlay motion
  std::string joints;
  double mass = 0.995;
  double smoothing = FeasibleRegionOptions{}.smoothing_deg;
  bool json = false;
};

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    if (comma > start) out.push_back(text.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

// Joints to draw: the paper's joints first in its order (Figs. 2 and 3), then the others in model order.
std::vector<const JointHistogram*> plot_order(const RegionModel& model, const std::string& joints) {
  std::vector<const JointHistogram*> out;
  if (!joints.empty()) {
    for (const auto& name : split_list(joints)) {
      const JointHistogram* h = model.find(utf8_from_bytes(name));
      if (!h) {
        std::string known;
        for (const auto& j : model.joints) known += (known.empty() ? "" : ", ") + j.joint;
        throw Error("--joints: the model has no joint '" + name + "' (it has: " + known + ")");
      }
      out.push_back(h);
    }
    return out;
  }
  for (const auto& name : paper_joint_order())
    if (const JointHistogram* h = model.find(name)) out.push_back(h);
  for (const auto& h : model.joints)
    if (std::find(out.begin(), out.end(), &h) == out.end()) out.push_back(&h);
  return out;
}

// (zeta, omega) per frame of one motion, by joint name (canonical where mapped), with its references.
struct Overlay {
  std::string label;
  std::string calibration;  // how the motion's angles were measured, for people
  std::map<std::string, std::vector<std::array<double, 2>>> trajectory;
  std::map<std::string, std::array<std::string, 3>> refs;
};

// Measured the way the model was learned (calibrated when the model is).
Overlay overlay_angles(const std::vector<std::string>& inputs, const RegionModel& model, const std::string& profile) {
  const MotionFile m = load_motion(inputs);
  RigProfile storage;
  const HumanoidMapping mapping = map_tested_humanoid(m, resolve_profile(profile, storage));
  const std::vector<std::string> labels = joint_labels(m.skeleton, &mapping);
  std::vector<ReferenceJoints> refs;  // the model's own references (the table it was learned with)
  for (const ModelJoint& j : model_joints_of(m.skeleton, mapping, model)) refs.push_back(j.refs);
  MotionAngles a = motion_angles(m.skeleton, m.motion, std::move(refs));
  Overlay o;
  if (model.calibration.empty()) {
    o.calibration = "not calibrated (the model holds the paper's raw angles)";
  } else {
    const RestCalibration c = rest_calibration(m.skeleton, mapping, a.refs, &m.motion, model.calibration);
    apply_rest_calibration(c, a);
    o.calibration = c.standing ? "calibrated from its " + c.source + " (" + std::to_string(c.calibrated_count()) + " of " +
                                     std::to_string(a.refs.size()) + " joints)"
                               : "NOT calibrated: " + c.reason + " (its trunk angles may be off against the model)";
  }
  o.label = std::filesystem::path(m.source).filename().string();
  for (size_t k = 0; k < a.refs.size(); ++k) {
    const ReferenceJoints& r = a.refs[k];
    const std::string& name = labels[r.joint];
    auto& t = o.trajectory[name];
    t.reserve(a.frames);
    for (int f = 0; f < a.frames; ++f) t.push_back({a.zeta(f, static_cast<int>(k)), a.omega(f, static_cast<int>(k))});
    o.refs[name] = {labels[r.refs[0]], labels[r.refs[1]], labels[r.refs[2]]};
  }
  return o;
}

int run_plot(const PlotArgs& a) {
  const RegionModel model = load_model_or_default(a.model, nullptr, a.table);
  const std::vector<const JointHistogram*> order = plot_order(model, a.joints);
  Overlay overlay;
  if (!a.overlay.empty()) overlay = overlay_angles(a.overlay, model, a.profile);

  const std::filesystem::path dir(a.output);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("cannot create folder " + dir.string() + ": " + ec.message());

  FeasibleRegionOptions fo;
  fo.mass = a.mass;
  fo.smoothing_deg = a.smoothing;
  std::vector<HeatmapIndexEntry> entries;
  nlohmann::json jj = nlohmann::json::array();
  std::vector<std::string> warnings;
  for (const JointHistogram* h : order) {
    HeatmapInput in;
    in.joint = h->joint;
    in.refs = h->refs;
    in.buildable = h->buildable;
    in.bin_deg = model.bin_deg();
    in.zeta_bins = model.zeta_bins();
    in.omega_bins = model.omega_bins();
    in.counts = h->counts;
    if (h->total() > 0) {
      const FeasibleRegion region(*h, model, fo);
      in.inside = region.inside();
      if (!region.tolerance().empty()) {
        in.core_inside = region.core_inside();
        in.tolerance_label = fmt::format("tolerance {:g} deg zeta, {:g} deg omega", region.tolerance().zeta_deg,
                                         region.tolerance().omega_deg);
      }
      in.share_of_square = region.share_of_square();
      in.share_of_sphere = region.share_of_sphere();
      in.mass = a.mass;
    }
    if (!a.overlay.empty()) {
      auto t = overlay.trajectory.find(h->joint);
      if (t == overlay.trajectory.end()) {
        warnings.push_back(fmt::format("{}: {} has no joint mapped to {}; no overlay", h->joint, overlay.label, h->joint));
      } else {
        in.trajectory = t->second;
        in.trajectory_label = overlay.label;
        if (overlay.refs[h->joint] != h->refs)
          warnings.push_back(fmt::format("{}: the motion's references ({}, {}, {}) differ from the model's ({}, {}, {})",
                                         h->joint, overlay.refs[h->joint][0], overlay.refs[h->joint][1],
                                         overlay.refs[h->joint][2], h->refs[0], h->refs[1], h->refs[2]));
      }
    }
    const Heatmap hm = draw_heatmap(in);
    const std::string file = heatmap_file_name(h->joint);
    write_text_file_atomic(dir / file, hm.svg);
    entries.push_back({h->joint, file, h->refs, h->buildable, hm.total, in.share_of_square, in.share_of_sphere});
    nlohmann::json j;
    j["joint"] = h->joint;
    j["file"] = (dir / file).string();
    j["refs"] = h->refs;
    j["buildable"] = h->buildable;
    j["total"] = hm.total;
    j["share_of_square"] = in.share_of_square ? nlohmann::json(*in.share_of_square) : nlohmann::json(nullptr);
    j["share_of_sphere"] = in.share_of_sphere ? nlohmann::json(*in.share_of_sphere) : nlohmann::json(nullptr);
    j["tolerance"] = {{"zeta_deg", h->tolerance.zeta_deg}, {"omega_deg", h->tolerance.omega_deg}};
    j["bytes"] = hm.svg.size();
    if (!in.trajectory.empty()) j["overlay_frames"] = in.trajectory.size();
    jj.push_back(std::move(j));
  }

  std::vector<std::string> notes;
  notes.push_back(fmt::format(
      "Model: {} joints, {} frames from {} files (profile {}, learned {}, vtmotion {}). Cells of {} degrees: zeta "
      "(vector angle) on x from 0 to 180, omega (torsion angle) on y from 0 to 360, increasing upward. Colours: "
      "log scale of the frame count, warm = frequent, white = never seen.",
      model.joints.size(), model.provenance.frames, model.provenance.files ? model.provenance.files : model.provenance.inputs.size(),
      model.profile.empty() ? "-" : model.profile, model.provenance.date.empty() ? "-" : model.provenance.date,
      model.provenance.tool_version.empty() ? "-" : model.provenance.tool_version, model.bin_deg()));
  notes.push_back(fmt::format(
      "Black outline: the feasible region, the smallest set of cells holding {}% of the counts after smoothing on the "
      "sphere ({} degrees). Shares: of the plot's square, and of the sphere's area (cells weighted by sin zeta).",
      100.0 * a.mass, a.smoothing));
  // Table I's quadruples that are one another read backwards (DOMAIN.md section 2), when the model uses them.
  auto refs_are = [&](const char* joint, std::array<std::string, 3> refs) {
    const JointHistogram* h = model.find(joint);
    return h && h->refs == refs;
  };
  if (refs_are("Spine", {"Hips", "RightUpLeg", "RightLeg"}) && refs_are("RightLeg", {"RightUpLeg", "Hips", "Spine"}))
    notes.push_back(
        "Reference joints: the paper's Table I (the default). Read backwards a torsion quadruple gives the same angle, "
        "so Spine (RightLeg, RightUpLeg, Hips, Spine) and RightLeg (Spine, Hips, RightUpLeg, RightLeg) always share "
        "omega, and so do Spine1 and RightUpLeg: their heat maps differ only in zeta.");
  else
    notes.push_back("Reference joints: as stored in the model (r1, r2, r3 under each plot).");
  if (!model.tolerance_fit.method.empty())
    notes.push_back(fmt::format(
        "Dashed outline and grey band: the region widened by its tolerance (per joint, in the caption), fitted by "
        "leave-one-subject-out on {} people so that the regions of the others hold {}% of a new person's frames; the "
        "solid outline is the core. check, the penalty and the sampler use the widened region.",
        model.tolerance_fit.subjects.size(), 100.0 * model.tolerance_fit.share));
  if (!a.overlay.empty())
    notes.push_back("Red line: the (zeta, omega) trajectory of " + overlay.label +
                    " (filled dot = first frame, open dot = last), broken where omega wraps; the motion is " +
                    overlay.calibration + ".");
  const std::string html = heatmap_index_html("Vector and torsion angle heat maps", notes, entries);
  write_text_file_atomic(dir / "index.html", html);

  for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
  if (a.json) {
    nlohmann::json out;
    out["folder"] = dir.string();
    out["index"] = (dir / "index.html").string();
    out["mass"] = a.mass;
    out["smoothing_deg"] = a.smoothing;
    if (!a.overlay.empty()) out["overlay"] = {{"motion", overlay.label}, {"calibration", overlay.calibration}};
    out["joints"] = std::move(jj);
    std::cout << json_text(out) << "\n";
    return 0;
  }
  size_t w = 5;
  for (const auto& e : entries) w = std::max(w, e.joint.size());
  std::cout << fmt::format("{:<{}}  {:>10}  {:>8}  {:>8}  {}\n", "joint", w, "frames", "square", "sphere", "file");
  for (const auto& e : entries) {
    auto pct = [](const std::optional<double>& s) { return s ? fmt::format("{:.1f}%", 100.0 * *s) : std::string("-"); };
    std::cout << fmt::format("{:<{}}  {:>10}  {:>8}  {:>8}  {}\n", e.joint, w, e.total, pct(e.share_of_square),
                             pct(e.share_of_sphere), (dir / e.file).string());
  }
  if (!a.overlay.empty()) std::cout << "overlay: " << overlay.label << ", " << overlay.calibration << "\n";
  std::cout << "index: " << (dir / "index.html").string() << "\n";
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "Draw one heat map per joint of a region model (SVG: zeta 0-180 on x, omega 0-360 on y, log colour scale, the "
      "feasible region's outline) and an index.html showing them in the paper's order with the feasible shares.");
  auto a = std::make_shared<PlotArgs>();
  app.add_option("MODEL", a->model, "region model JSON (default: the shipped model, or $VTMOTION_MODEL)");
  add_model_table_option(app, a->table);
  app.add_option("-o,--output", a->output, "output folder (created; SVGs and index.html are replaced)")->required();
  app.add_option("--overlay", a->overlay, "draw this motion's (zeta, omega) trajectory on each plot (BVH, or ASF AMC)")
      ->expected(1, 2);
  app.add_option("--profile", a->profile, "rig profile of the --overlay motion: built-in name or JSON file (default: detected)");
  app.add_option("--joints", a->joints, "only these joints, comma-separated (model names), in this order");
  app.add_option("--mass", a->mass, "share of the smoothed counts the feasible region keeps (default 0.995; as check --mass)")
      ->check(number_in(1e-9, 1.0));
  app.add_option("--model-mass", a->mass, "the old name of --mass")->check(number_in(1e-9, 1.0))->group("");  // hidden alias
  app.add_option("--smoothing", a->smoothing, "smoothing kernel's angular standard deviation in degrees (default 2)")
      ->check(number_in(0.0, 45.0));
  app.add_flag("--json", a->json, "print JSON (per joint: file, refs, total, share_of_square, share_of_sphere)");
  run = [a] { return run_plot(*a); };
}
Register reg("plot", setup);

}  // namespace
}  // namespace vtmotion::cli
