// vtmotion convert INPUT -o OUT.bvh [--order ZXY] [--frames A:B[:STEP]] [--sanitize-names]
#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "vtmotion/gltf_writer.hpp"

namespace vtmotion::cli {
namespace {

int run_convert(const std::vector<std::string>& inputs, const std::string& output, const std::string& order,
                const std::string& frames, bool sanitize) {
  BvhWriteOptions opt;
  if (!order.empty()) {
    opt.order = parse_euler_order(order);
    if (!opt.order) throw UsageError("--order must be one of XYZ XZY YXZ YZX ZXY ZYX, not '" + order + "'");
  }
  if (!frames.empty()) opt.frames = frame_range_argument(frames, true);
  opt.sanitize_names = sanitize;
  refuse_output_over_inputs(output, inputs);
  const MotionFile m = load_motion(inputs);
  write_output(output, write_motion_for(output, m.skeleton, m.motion, opt));
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "Write a BVH that Blender, Assimp and three.js all load (root with 6 channels and OFFSET 0; other joints 3 "
      "rotation channels, or 6 with OFFSET 0 where their position channels vary over the written frames, as on "
      "Bandai-Namco rigs; an End Site on every chain; shortest round-trip numbers). --frames A:B:STEP keeps every "
      "STEP-th frame and multiplies the frame time by STEP, so the clip keeps its speed. With -o OUT.glb or OUT.gltf, glTF 2.0 "
      "instead (docs/notes/gltf.md). INPUT is a BVH file or "
      "SKELETON.asf MOTION.amc. The output is written to a temporary file and renamed, never left half-written.");
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto order = std::make_shared<std::string>();
  auto frames = std::make_shared<std::string>();
  auto sanitize = std::make_shared<bool>(false);
  add_motion_argument(app, "INPUT", *inputs);
  app.add_option("-o,--output", *out, "output BVH file ('-' for standard output), or glTF 2.0 when it ends in .glb or .gltf (skeleton, skin and "
                 "animation; --order and --sanitize-names concern BVH only)")->required();
  app.add_option("--order", *order, "rewrite every joint's rotation channels in this Euler order (e.g. ZXY); default: keep each joint's own");
  app.add_option("--frames", *frames, "frames A:B[:STEP], half-open, 0-based");
  app.add_flag("--sanitize-names", *sanitize,
               "replace ':' and '.' in joint names with '_': three.js's PropertyBinding cannot bind such names "
               "(Mixamo's 'mixamorig:Hips') and leaves those bones in rest pose");
  run = [=] { return run_convert(*inputs, *out, *order, *frames, *sanitize); };
}
Register reg("convert", setup);

}  // namespace
}  // namespace vtmotion::cli
