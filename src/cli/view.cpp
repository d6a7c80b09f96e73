// vtmotion view MOTION... -o PAGE.html [--model MODEL | --no-model] [--summary S.json] [--name N]...: a page
// that plays the motions side by side in the browser (view_page.hpp).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "cli/region_options.hpp"
#include "cli/view_options.hpp"
#include "vtmotion/view_page.hpp"

namespace vtmotion::cli {
namespace {

struct ViewArgs {
  std::vector<std::string> inputs, names;
  std::string output, model, table, summary, three, title, profile;
  bool no_model = false, no_contacts = false;
  double near = 5.0;
};

bool has_extension(const std::string& p, const char* ext) {
  std::string e = std::filesystem::path(p).extension().string();
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == ext;
}

// "A.bvh B.bvh S.asf M.amc" -> {A.bvh}, {B.bvh}, {S.asf, M.amc}.
std::vector<std::vector<std::string>> group_inputs(const std::vector<std::string>& in) {
  std::vector<std::vector<std::string>> out;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (has_extension(in[i], ".asf")) {
      if (i + 1 >= in.size() || !has_extension(in[i + 1], ".amc"))
        throw UsageError("'" + in[i] + "' must be followed by its .amc motion");
      out.push_back({in[i], in[i + 1]});
      ++i;
    } else {
      out.push_back({in[i]});
    }
  }
  return out;
}

// Contacts of a retarget summary (its "contacts"[].intervals, frames of the output), for the output and,
// shifted to its own frames, for the source.
struct SummaryContacts {
  std::string source, output;
  int first_frame = 0, frame_step = 1;
  std::vector<ViewContacts> contacts;
};

SummaryContacts read_summary(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text_file(path));
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not a JSON summary: " + e.what());
  }
  SummaryContacts s;
  s.source = j.value("source", "");
  s.output = j.value("output", "");
  s.first_frame = j.value("first_frame", 0);
  s.frame_step = std::max(1, j.value("frame_step", 1));
  if (!j.contains("contacts") || !j["contacts"].is_array()) throw Error(path + ": the summary has no \"contacts\" list");
  for (const auto& c : j["contacts"]) {
    if (!c.is_object() || !c.contains("intervals"))
      throw Error(path + ": a contact has no \"intervals\" (a summary of an older vtmotion retarget: run it again)");
    ViewContacts vc;
    vc.joint = c.value("joint", "");
    for (const auto& r : c["intervals"]) {
      if (!r.is_array() || r.size() != 2 || !r[0].is_number_integer() || !r[1].is_number_integer())
        throw Error(path + ": contact intervals must be [begin, end] frame pairs");
      vc.runs.emplace_back(r[0].get<int>(), r[1].get<int>());
    }
    s.contacts.push_back(std::move(vc));
  }
  return s;
}

int run_view(const ViewArgs& a) {
  const auto groups = group_inputs(a.inputs);
  if (!a.names.empty() && a.names.size() != groups.size())
    throw UsageError(fmt::format("--name given {} times for {} motions", a.names.size(), groups.size()));
  std::vector<std::string> all_inputs = a.inputs;
  if (!a.summary.empty()) all_inputs.push_back(a.summary);
  if (!a.model.empty()) all_inputs.push_back(a.model);
  refuse_output_over_inputs(a.output, all_inputs);
  std::optional<SummaryContacts> summary;
  if (!a.summary.empty()) {
    summary = read_summary(a.summary);
    // The contacts belong to that retarget's source and output: a summary of another retarget is refused.
    bool matches = false;
    for (const auto& g : groups)
      matches = matches || same_file(summary->source, g.back()) || same_file(summary->output, g.back());
    if (!matches)
      throw UsageError("--summary " + a.summary + " is of the retarget " + summary->source + " -> " + summary->output +
                       ", and neither file is among the motions given");
  }
  ViewPageOptions opt;
  opt.three_dir = resolve_three_dir(a.three);
  opt.near_border_deg = a.near;
  opt.detect_contacts = !a.no_contacts;
  std::optional<RegionModel> model;
  if (!a.no_model) {
    model = load_model_or_default(a.model, nullptr, a.table);
    opt.model = &*model;
  }
  RigProfile storage;
  const RigProfile* profile = resolve_profile(a.profile, storage);
  std::vector<ViewMotion> motions;
  for (std::size_t i = 0; i < groups.size(); ++i) {
    ViewMotion vm;
    vm.motion = load_motion(groups[i]);
    use_utf8_names(vm.motion);
    vm.name = a.names.empty() ? std::filesystem::path(groups[i].back()).filename().string() : a.names[i];
    vm.profile = profile;
    if (summary) {
      const bool is_source = !summary->source.empty() && same_file(summary->source, groups[i].back());
      const bool is_output = same_file(summary->output, groups[i].back());
      std::vector<ViewContacts> c = is_source || is_output ? summary->contacts : std::vector<ViewContacts>{};
      if (is_source)
        for (auto& x : c)
          for (auto& [b, e] : x.runs) {
            b = summary->first_frame + b * summary->frame_step;
            e = summary->first_frame + e * summary->frame_step;
          }
      vm.contacts = std::move(c);
    }
    motions.push_back(std::move(vm));
  }
  opt.title = a.title.empty() ? "vtmotion view: " + motions.front().name : a.title;
  const ViewPage page = build_view_page(motions, opt);
  write_output(a.output, page.html);
  std::cout << fmt::format("{}: {} motion{}, {:.2f} MB (three.js {:.2f} MB, motions {:.2f} MB)\n", a.output, motions.size(),
                           motions.size() == 1 ? "" : "s", page.html.size() / 1e6, page.three_bytes / 1e6,
                           page.motion_bytes / 1e6);
  for (const auto& m : page.motions) {
    std::cout << fmt::format("  {}: {} frames, {} joints, {} coloured against the model, {} contact runs", m.name, m.frames,
                             m.joints, m.checked_joints, m.contact_runs);
    if (!m.not_coloured.empty()) std::cout << " (no colours: " << m.not_coloured << ")";
    std::cout << "\n";
  }
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "Write one self-contained HTML page (no network; opens from file://) that plays the motions side by side on "
      "one floor grid, in sync: bones coloured by their joint's state against the region model (inside, near the "
      "border, outside: the distance check uses), planted feet marked on the floor, and on hover or click a joint's "
      "name, (zeta, omega), distance to its region and a heat map with the trail. Keys: space play/pause, left/right "
      "a frame (shift: 10), home/end, - and + speed, l loop, f follow the roots, c camera, esc deselect. three.js "
      "(npm package three, MIT) is embedded from --three DIR, $VTMOTION_THREE_DIR or build/threejs "
      "(tools/install_clients.sh installs it). Exit codes: 0 done, 1 a bad input or a missing three.js, 2 bad usage.");
  auto a = std::make_shared<ViewArgs>();
  app.add_option("MOTION", a->inputs, "motions: FILE.bvh, or SKELETON.asf MOTION.amc, one after the other")->required();
  app.add_option("-o,--output", a->output, "the page to write (HTML)")->required();
  app.add_option("--model", a->model, "region model for the colours (default: the shipped model; env VTMOTION_MODEL)");
  add_model_table_option(app, a->table);
  app.add_flag("--no-model", a->no_model, "no colours, read-out or heat maps");
  app.add_option("--summary", a->summary,
                 "a retarget --summary JSON: its contacts are drawn on its output and, in its own frames, on its source "
                 "(instead of contacts detected on each motion)");
  app.add_flag("--no-contacts", a->no_contacts, "do not detect contacts (a --summary's are still drawn)");
  app.add_option("--name", a->names, "label of each motion, in order (default: the file names)");
  app.add_option("--title", a->title, "page title");
  app.add_option("--profile", a->profile, "rig profile name or profile JSON file (default: the best built-in per motion)");
  app.add_option("--near", a->near, "a joint inside its region but within this many degrees of the border is 'near'")
      ->default_val(5.0)
      ->check(number_in(0.0, 90.0));
  app.add_option("--three", a->three, "three.js package folder or npm prefix (default: $VTMOTION_THREE_DIR, build/threejs)");
  run = [a] { return run_view(*a); };
}
Register reg("view", setup);

}  // namespace
}  // namespace vtmotion::cli
