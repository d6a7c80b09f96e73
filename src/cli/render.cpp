// vtmotion render MOTION -o OUT.svg [--frames A:B:STEP] [--views front,side] [--highlight JOINT] [--end-sites]:
// a filmstrip of stick figures as SVG.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "vtmotion/filmstrip.hpp"
#include "vtmotion/text.hpp"

namespace vtmotion::cli {
namespace {

struct RenderArgs {
  std::vector<std::string> inputs;
  std::string output;
  std::string frames;
  std::string views = "front,side";
  std::string highlight;
  std::string up;
  double height = 220.0;
  bool end_sites = false;
  bool json = false;
};

std::vector<FilmstripView> parse_views(const std::string& text) {
  std::vector<FilmstripView> views;
  size_t start = 0;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    const std::string v = text.substr(start, comma - start);
    if (v == "front") views.push_back(FilmstripView::Front);
    else if (v == "side") views.push_back(FilmstripView::Side);
    else throw UsageError("--views: unknown view '" + v + "' (use front, side or front,side)");
    start = comma + 1;
  }
  return views;
}

int run_render(const RenderArgs& a) {
  refuse_output_over_inputs(a.output, a.inputs);
  const MotionFile m = load_motion(a.inputs);
  FilmstripOptions o;
  if (!a.frames.empty()) {
    const FrameRange r = resolve(frame_range_argument(a.frames, true), m.motion.frame_count);
    for (int f = r.begin; f < r.end; f += r.step) o.frames.push_back(f);
  }
  o.views = parse_views(a.views);
  if (!a.highlight.empty()) {
    // Names were read as UTF-8 (outputs.hpp): the argument is taken the same way.
    o.highlight_joint = m.skeleton.find(utf8_from_bytes(a.highlight));
    if (!o.highlight_joint) throw Error("--highlight: the skeleton has no joint named '" + a.highlight + "'");
  }
  if (!a.up.empty()) {
    if (a.up == "x" || a.up == "X") o.up_axis = 0;
    else if (a.up == "y" || a.up == "Y") o.up_axis = 1;
    else if (a.up == "z" || a.up == "Z") o.up_axis = 2;
    else throw UsageError("--up: use x, y or z");
  }
  o.end_sites = a.end_sites;
  o.figure_height_px = a.height;
  o.title = std::filesystem::path(m.source).filename().string() + fmt::format("  ({} frames, {:.3g} fps)", m.motion.frame_count, 1.0 / m.motion.frame_time);
  const Filmstrip f = draw_filmstrip(m.skeleton, m.motion, o);
  write_output(a.output, f.svg);
  const char* axis = "XYZ";
  std::ostream& info = (a.output.empty() || a.output == "-") ? std::cerr : std::cout;
  if (a.json) {
    nlohmann::json j;
    j["output"] = a.output;
    j["frames"] = f.frames;
    j["views"] = o.views.size();
    j["up_axis"] = std::string(1, axis[f.up_axis]);
    j["bones_per_figure"] = f.bones_per_figure;
    j["joints_per_figure"] = f.joints_per_figure;
    j["floor"] = f.floor;
    j["top"] = f.top;
    j["scale_px_per_unit"] = f.scale_px_per_unit;
    j["width_px"] = f.width_px;
    j["height_px"] = f.height_px;
    j["bytes"] = f.svg.size();
    info << json_text(j) << "\n";
  } else {
    info << fmt::format("wrote {}: {} frames x {} views, {} bones per figure, up axis {}, floor {:.4g}, {:.0f}x{:.0f} px, {} bytes\n",
                        a.output.empty() ? "-" : a.output, f.frames.size(), o.views.size(), f.bones_per_figure,
                        axis[f.up_axis], f.floor, f.width_px, f.height_px, f.svg.size());
  }
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "Draw a filmstrip of stick figures (SVG): one column per frame labelled with its number and time, one row per "
      "view (front: X-Y, side: Z-Y when Y is up), the floor at the lowest point shown, one scale for all figures.");
  auto a = std::make_shared<RenderArgs>();
  add_motion_argument(app, "MOTION", a->inputs);
  app.add_option("-o,--output", a->output, "output SVG ('-' = standard output)")->required();
  app.add_option("--frames", a->frames, "frames A:B:STEP (0-based, half-open; default: 8 evenly spaced)");
  app.add_option("--views", a->views, "views as rows: front, side or front,side (default)");
  app.add_option("--highlight", a->highlight, "colour this joint and its descendants (the limb) red");
  app.add_flag("--end-sites", a->end_sites, "also draw End Site bones");
  app.add_option("--up", a->up, "up axis x, y or z (default: Y, unless the rest pose and the shown frames are both clearly taller along another axis)");
  app.add_option("--height", a->height, "figure height in pixels (default 220)")->check(number_in(20.0, 4000.0));
  app.add_flag("--json", a->json, "print a JSON summary (frames, up_axis, bones_per_figure, floor, scale) instead of a line");
  run = [a] { return run_render(*a); };
}
Register reg("render", setup);

}  // namespace
}  // namespace vtmotion::cli
