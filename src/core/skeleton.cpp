#include "vtmotion/skeleton.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

#include "vtmotion/error.hpp"

namespace vtmotion {

namespace {
constexpr std::array<std::string_view, 6> kChannelNames = {"Xposition", "Yposition", "Zposition",
                                                           "Xrotation", "Yrotation", "Zrotation"};
bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}
}  // namespace

std::string_view to_string(Channel c) { return kChannelNames[static_cast<int>(c)]; }

std::optional<Channel> parse_channel(std::string_view name) {
  for (int i = 0; i < 6; ++i)
    if (iequals(name, kChannelNames[i])) return static_cast<Channel>(i);
  return std::nullopt;
}

Skeleton::Skeleton(std::vector<Joint> joints) : joints_(std::move(joints)) {
  const int n = static_cast<int>(joints_.size());
  layouts_.resize(n);
  parents_.resize(n);
  children_.assign(n, {});
  int next_channel = 0;
  for (int i = 0; i < n; ++i) {
    Joint& j = joints_[i];
    if (j.parent >= i || j.parent < -1) throw Error("joint '" + j.name + "': parent must come before it");
    if (!j.offset.allFinite()) throw Error("joint '" + j.name + "': offset is not finite");
    for (const auto& e : j.end_sites)
      if (!e.allFinite()) throw Error("joint '" + j.name + "': end site offset is not finite");
    if (!by_name_.emplace(j.name, i).second) throw Error("duplicate joint name '" + j.name + "'");
    parents_[i] = j.parent;
    if (j.parent >= 0) children_[j.parent].push_back(i);
    j.first_channel = next_channel;
    JointLayout& l = layouts_[i];
    bool seen_pos[3] = {false, false, false}, seen_rot[3] = {false, false, false};
    for (size_t k = 0; k < j.channels.size(); ++k) {
      const Channel c = j.channels[k];
      const int a = axis_of(c);
      const int index = next_channel + static_cast<int>(k);
      if (is_rotation(c)) {
        if (seen_rot[a]) throw Error("joint '" + j.name + "': rotation channel listed twice");
        seen_rot[a] = true;
        l.rotation_axis[l.rotation_count] = a;
        l.rotation_channel[l.rotation_count] = index;
        ++l.rotation_count;
      } else {
        if (seen_pos[a]) throw Error("joint '" + j.name + "': position channel listed twice");
        seen_pos[a] = true;
        l.position_channel[a] = index;
      }
    }
    next_channel += static_cast<int>(j.channels.size());
  }
  channel_count_ = next_channel;
  // Depth-first: each joint follows its parent's subtree-so-far, so every subtree is contiguous.
  std::vector<int> stack;
  for (int i = 0; i < n; ++i) {
    while (!stack.empty() && stack.back() != joints_[i].parent) stack.pop_back();
    if (stack.empty() && joints_[i].parent >= 0) throw Error("joint '" + joints_[i].name + "' is not in depth-first order");
    stack.push_back(i);
  }
}

std::optional<int> Skeleton::find(std::string_view name) const {
  auto it = by_name_.find(std::string(name));
  if (it == by_name_.end()) return std::nullopt;
  return it->second;
}

std::optional<EulerOrder> Skeleton::rotation_order(int i) const {
  const auto& l = layouts_[i];
  if (l.rotation_count != 3) return std::nullopt;
  return euler_order_from_axes(l.rotation_axis[0], l.rotation_axis[1], l.rotation_axis[2]);
}

std::vector<Eigen::Vector3d> Skeleton::rest_positions() const {
  std::vector<Eigen::Vector3d> p(joints_.size());
  for (size_t i = 0; i < joints_.size(); ++i)
    p[i] = joints_[i].parent < 0 ? joints_[i].offset : Eigen::Vector3d(p[joints_[i].parent] + joints_[i].offset);
  return p;
}

int Skeleton::body_root() const {
  int j = 0;
  while (j < joint_count() && children_[j].size() == 1) j = children_[j][0];
  // A chain without a branch (no body to tell apart): all of it.
  return j < joint_count() && !children_[j].empty() ? j : 0;
}

bool Skeleton::in_body(int joint) const {
  const int b = body_root();
  for (int j = joint; j >= 0; j = parent(j))
    if (j == b) return true;
  return false;
}

double Skeleton::rest_height() const {
  const auto p = rest_positions();
  if (p.empty()) return 0.0;
  const int b = body_root();
  Eigen::Vector3d lo = p[b], hi = p[b];
  for (size_t i = 0; i < p.size(); ++i) {
    if (!in_body(static_cast<int>(i))) continue;
    lo = lo.cwiseMin(p[i]);
    hi = hi.cwiseMax(p[i]);
    for (const auto& e : joints_[i].end_sites) {
      lo = lo.cwiseMin(p[i] + e);
      hi = hi.cwiseMax(p[i] + e);
    }
  }
  return (hi - lo).maxCoeff();
}

}  // namespace vtmotion
