// vtmotion info FILE [--json]: the skeleton and timing of a motion file.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/common.hpp"
#include "cli/outputs.hpp"

namespace vtmotion::cli {
namespace {

std::string channel_list(const Joint& j) {
  std::string s;
  for (Channel c : j.channels) {
    if (!s.empty()) s += ' ';
    s += to_string(c);
  }
  return s;
}

int run_info(const std::vector<std::string>& inputs, bool json) {
  const MotionFile m = load_motion(inputs);
  const Skeleton& sk = m.skeleton;
  if (json) {
    nlohmann::json j;
    j["file"] = m.source;
    j["frames"] = m.motion.frame_count;
    j["frame_time"] = m.motion.frame_time;
    j["duration"] = m.motion.duration();
    j["channels"] = sk.channel_count();
    j["rest_height"] = sk.rest_height();
    if (!m.root_offset_reason.empty()) {
      j["root_offset"] = std::string(to_string(m.root_offset));
      j["root_offset_reason"] = m.root_offset_reason;
    }
    auto& joints = j["joints"] = nlohmann::json::array();
    for (int i = 0; i < sk.joint_count(); ++i) {
      const Joint& jt = sk.joint(i);
      nlohmann::json o;
      o["name"] = jt.name;
      o["parent"] = jt.parent < 0 ? nlohmann::json(nullptr) : nlohmann::json(sk.joint(jt.parent).name);
      o["offset"] = {jt.offset.x(), jt.offset.y(), jt.offset.z()};
      auto& ch = o["channels"] = nlohmann::json::array();
      for (Channel c : jt.channels) ch.push_back(std::string(to_string(c)));
      const auto order = sk.rotation_order(i);
      o["rotation_order"] = order ? nlohmann::json(std::string(to_string(*order))) : nlohmann::json(nullptr);
      o["zero_length"] = jt.parent >= 0 && jt.offset.norm() == 0.0;
      auto& ends = o["end_sites"] = nlohmann::json::array();
      for (const auto& e : jt.end_sites) ends.push_back({e.x(), e.y(), e.z()});
      joints.push_back(std::move(o));
    }
    j["warnings"] = nlohmann::json::array();
    for (const auto& w : m.warnings) j["warnings"].push_back(ParseError(w.where, w.message).what());
    std::cout << json_text(j) << "\n";
    return 0;
  }
  std::cout << fmt::format("file        {}\nframes      {}\nframe time  {} s ({:.3f} fps)\nduration    {:.3f} s\njoints      {}\nchannels    {}\nrest height {:.6g}\n",
                           m.source, m.motion.frame_count, m.motion.frame_time, 1.0 / m.motion.frame_time,
                           m.motion.duration(), sk.joint_count(), sk.channel_count(), sk.rest_height());
  if (!m.root_offset_reason.empty())
    std::cout << fmt::format("root offset {} ({})\n", to_string(m.root_offset), m.root_offset_reason);
  std::cout << "\n";
  size_t w = 5;
  for (const auto& jt : sk.joints()) w = std::max(w, jt.name.size());
  std::cout << fmt::format("{:>3}  {:<{}}  {:<{}}  {:>30}  {}\n", "#", "joint", w, "parent", w, "offset", "channels");
  std::vector<std::string> zero;
  for (int i = 0; i < sk.joint_count(); ++i) {
    const Joint& jt = sk.joint(i);
    const std::string parent = jt.parent < 0 ? "-" : sk.joint(jt.parent).name;
    std::cout << fmt::format("{:>3}  {:<{}}  {:<{}}  {:>9.5g} {:>9.5g} {:>9.5g}  {}\n", i, jt.name, w, parent, w, jt.offset.x(),
                             jt.offset.y(), jt.offset.z(), channel_list(jt));
    if (jt.parent >= 0 && jt.offset.norm() == 0.0) zero.push_back(jt.name);
  }
  std::cout << "\nzero-length joints (" << zero.size() << "):";
  for (const auto& z : zero) std::cout << ' ' << z;
  std::cout << "\n";
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description("Print joints (parents, offsets, channel orders, zero-length joints), frames, frame time and duration.");
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto json = std::make_shared<bool>(false);
  add_motion_argument(app, "FILE", *inputs);
  app.add_flag("--json", *json, "print JSON (frames, frame_time, joints[{name, parent, offset, channels}])");
  run = [=] { return run_info(*inputs, *json); };
}
Register reg("info", setup);

}  // namespace
}  // namespace vtmotion::cli
