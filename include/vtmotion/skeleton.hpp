#pragma once
// An immutable, flat skeleton: joints in depth-first order with parents[i] < i.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "vtmotion/rotation.hpp"

namespace vtmotion {

enum class Channel : unsigned char { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };
std::string_view to_string(Channel c);
std::optional<Channel> parse_channel(std::string_view name);  // exact BVH spelling, case-insensitive
inline bool is_rotation(Channel c) { return c >= Channel::Xrotation; }
inline int axis_of(Channel c) { return static_cast<int>(c) % 3; }

struct Joint {
  std::string name;
  int parent = -1;                       // -1 for a root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // rest translation from the parent, parent frame
  std::vector<Channel> channels;         // as listed in the file
  int first_channel = 0;                 // index of channels[0] in a motion row
  std::vector<Eigen::Vector3d> end_sites;  // End Site offsets in this joint's frame (usually 0 or 1)
};

// Per-joint channel layout precomputed for kinematics.
struct JointLayout {
  int rotation_count = 0;             // 0..3
  std::array<int, 3> rotation_axis{};  // axis of the k-th listed rotation channel
  std::array<int, 3> rotation_channel{};  // motion-row index of the k-th rotation channel
  std::array<int, 3> position_channel{-1, -1, -1};  // motion-row index of X/Y/Z position, -1 = none
  bool has_position() const { return position_channel[0] >= 0 || position_channel[1] >= 0 || position_channel[2] >= 0; }
};

class Skeleton {
 public:
  Skeleton() = default;
  // Validates (depth-first order, parents[i] < i, unique names, finite offsets) and precomputes
  // the layout; throws vtmotion::Error on violation.
  explicit Skeleton(std::vector<Joint> joints);

  int joint_count() const { return static_cast<int>(joints_.size()); }
  int channel_count() const { return channel_count_; }
  const std::vector<Joint>& joints() const { return joints_; }
  const Joint& joint(int i) const { return joints_[i]; }
  const JointLayout& layout(int i) const { return layouts_[i]; }
  int parent(int i) const { return joints_[i].parent; }
  const std::vector<int>& parents() const { return parents_; }
  const std::vector<int>& children(int i) const { return children_[i]; }
  std::optional<int> find(std::string_view name) const;
  // The rotation order of a joint with 3 rotation channels; otherwise nullopt.
  std::optional<EulerOrder> rotation_order(int i) const;
  // Rest (all channels zero, offsets only) world positions of joints.
  std::vector<Eigen::Vector3d> rest_positions() const;
  // The joint where the body starts: the root, or, below a chain of joints with one child each above it
  // (Bandai Namco's joint_Root, CC_Base's RL_BoneRoot: root joints that may lie far from the body), the
  // first joint with more than one child (the root for a chain without a branch). Extents, up axes and floors are the body's, never a far
  // root's.
  int body_root() const;
  // Whether a joint is the body root or below it.
  bool in_body(int joint) const;
  // Largest extent of the body's rest points (body_root and below, end sites included) along an axis.
  double rest_height() const;

 private:
  std::vector<Joint> joints_;
  std::vector<JointLayout> layouts_;
  std::vector<int> parents_;
  std::vector<std::vector<int>> children_;
  std::unordered_map<std::string, int> by_name_;
  int channel_count_ = 0;
};

}  // namespace vtmotion
