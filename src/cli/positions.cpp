// vtmotion positions FILE [--frames A:B] [-o OUT.csv]: world joint positions as CSV.
#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "vtmotion/kinematics.hpp"

namespace vtmotion::cli {
namespace {

int run_positions(const std::vector<std::string>& inputs, const std::string& frames, const std::string& output, bool end_sites) {
  refuse_output_over_inputs(output, inputs);
  const MotionFile m = load_motion(inputs);
  const Skeleton& sk = m.skeleton;
  // All frames by default: none of a valid 0-frame file (a header-only CSV); an explicit range must exist.
  FrameRange range{0, m.motion.frame_count, 1};
  if (!frames.empty()) range = resolve(frame_range_argument(frames, false), m.motion.frame_count);
  std::string csv = "frame,joint,x,y,z\n";
  csv.reserve(static_cast<size_t>(range.end - range.begin) * sk.joint_count() * 48);
  KinematicsWorkspace<double> ws;
  std::vector<Eigen::Vector3d> ends;
  std::vector<std::string> end_names;
  for (int i = 0; i < sk.joint_count(); ++i)
    for (size_t k = 0; k < sk.joint(i).end_sites.size(); ++k)
      end_names.push_back(sk.joint(i).name + (k == 0 ? "_EndSite" : "_EndSite" + std::to_string(k + 1)));
  Progress progress("positions", range.end - range.begin);
  auto row = [&](int f, const std::string& name, const Eigen::Vector3d& p) {
    const std::string fs = std::to_string(f);
    csv += fs;
    csv += ',';
    append_csv_field(csv, name);
    for (int a = 0; a < 3; ++a) {
      csv += ',';
      append_number(csv, p[a]);
    }
    csv += '\n';
  };
  for (int f = range.begin; f < range.end; ++f) {
    forward_kinematics_fast(sk, m.motion.frame(f).data(), ws);
    for (int i = 0; i < sk.joint_count(); ++i) row(f, sk.joint(i).name, ws.world_position[i]);
    if (end_sites) {
      end_site_positions(sk, ws, ends);
      for (size_t e = 0; e < ends.size(); ++e) row(f, end_names[e], ends[e]);
    }
    progress.update(f - range.begin + 1);
  }
  write_output(output, csv);
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description("Write world joint positions as CSV (frame,joint,x,y,z), in the file's axes and units. Frames are numbered from 0.");
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto frames = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto ends = std::make_shared<bool>(false);
  add_motion_argument(app, "FILE", *inputs);
  app.add_option("--frames", *frames, "half-open frame range A:B (0-based; A: and :B allowed)");
  app.add_option("-o,--output", *out, "output CSV (default: standard output)");
  app.add_flag("--end-sites", *ends, "also write End Sites as rows named <joint>_EndSite");
  run = [=] { return run_positions(*inputs, *frames, *out, *ends); };
}
Register reg("positions", setup);

}  // namespace
}  // namespace vtmotion::cli
