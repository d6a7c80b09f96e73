#include "vtmotion/body_scale.hpp"

#include <cmath>
#include <fmt/format.h>
#include <set>
#include <sstream>

#include "vtmotion/error.hpp"

namespace vtmotion {

namespace {

std::string strip_side(const std::string& c) {
  if (c.rfind("Left", 0) == 0) return c.substr(4);
  if (c.rfind("Right", 0) == 0) return c.substr(5);
  return c;
}

// Segment of the bone that ends at a joint of this canonical name ("" if none).
std::string segment_ending_at(const std::string& canonical) {
  const std::string c = strip_side(canonical);
  if (c == "Leg") return "thigh";
  if (c == "Foot") return "shin";
  if (c == "ToeBase" || c == "ToeEnd") return "foot";
  if (c == "ForeArm") return "upperarm";
  if (c == "Hand") return "forearm";
  if (c.rfind("Hand", 0) == 0 || c == "FingerBase") return "hand";  // HandIndex1 ...
  if (c == "UpLeg" || c == "HipJoint") return "hips";
  if (c == "Shoulder" || c == "Arm") return "shoulders";
  if (c == "LowerBack" || c == "Spine" || c == "Spine1" || c == "LowerNeck") return "spine";
  if (c == "Neck" || c == "Head") return "neck";
  if (c == "HeadEnd" || c == "Eye") return "head";
  return "";
}

// Segment of the End Sites of a joint of this canonical name.
std::string segment_of_end(const std::string& canonical) {
  const std::string c = strip_side(canonical);
  if (c == "ToeBase" || c == "ToeEnd" || c == "Foot") return "foot";
  if (c == "Hand" || c.rfind("Hand", 0) == 0 || c == "FingerBase") return "hand";
  if (c == "Head" || c == "HeadEnd" || c == "Eye") return "head";
  if (c == "Neck") return "neck";
  return "";
}

int require(const HumanoidMapping& m, const char* canonical, std::vector<std::string>& missing) {
  const auto j = m.joint_of(canonical);
  if (!j) {
    missing.emplace_back(canonical);
    return -1;
  }
  return *j;
}

// Length of the rest path from ancestor a down to joint d (sum of offsets), or -1 if a is not an ancestor.
double path_length(const Skeleton& s, int a, int d) {
  double len = 0;
  int j = d;
  while (j >= 0 && j != a) {
    len += s.joint(j).offset.norm();
    j = s.parent(j);
  }
  return j == a ? len : -1.0;
}

}  // namespace

BodyMeasures body_measures(const Skeleton& skeleton, const HumanoidMapping& mapping) {
  std::vector<std::string> missing;
  const int hips = require(mapping, "Hips", missing);
  const int head = require(mapping, "Head", missing);
  int up[2], leg[2], foot[2];
  const char* names[2][3] = {{"LeftUpLeg", "LeftLeg", "LeftFoot"}, {"RightUpLeg", "RightLeg", "RightFoot"}};
  for (int s = 0; s < 2; ++s) {
    up[s] = require(mapping, names[s][0], missing);
    leg[s] = require(mapping, names[s][1], missing);
    foot[s] = require(mapping, names[s][2], missing);
  }
  if (!missing.empty()) {
    std::string list;
    for (const auto& n : missing) list += (list.empty() ? "" : ", ") + n;
    throw Error("not a humanoid with legs and a head: no joint maps to " + list);
  }
  BodyMeasures b;
  const auto rest = skeleton.rest_positions();
  double leg_sum = 0, ankle_to_hips = 0;
  for (int s = 0; s < 2; ++s) {
    leg_sum += (rest[leg[s]] - rest[up[s]]).norm() + (rest[foot[s]] - rest[leg[s]]).norm();
    const double p = path_length(skeleton, hips, foot[s]);
    if (p < 0) throw Error("the feet are not below the hips in the hierarchy");
    ankle_to_hips += p;
  }
  b.leg_length = leg_sum / 2;
  const double up_len = path_length(skeleton, hips, head);
  if (up_len < 0) throw Error("the head is not below the hips in the hierarchy");
  b.body_height = ankle_to_hips / 2 + up_len;
  if (!(b.leg_length > 0) || !(b.body_height > 0)) throw Error("the legs have zero length at rest");
  return b;
}

const std::vector<std::string>& body_segment_names() {
  static const std::vector<std::string> n = {"thigh", "shin",  "foot", "upperarm", "forearm",  "hand",
                                             "spine", "neck",  "head", "hips",     "shoulders"};
  return n;
}

std::map<std::string, double> parse_scale_spec(const std::string& spec) {
  std::map<std::string, double> out;
  const auto& names = body_segment_names();
  auto valid = [&] {
    std::string s;
    for (const auto& n : names) s += n + ", ";
    return s + "legs, arms, all";
  };
  std::stringstream ss(spec);
  std::string item;
  bool any = false;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw Error("scale: \"" + item + "\" is not SEGMENT=FACTOR (segments: " + valid() + ")");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    double f = 0;
    try {
      std::size_t used = 0;
      f = std::stod(value, &used);
      if (used != value.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw Error("scale: \"" + value + "\" is not a number (in \"" + item + "\")");
    }
    if (!std::isfinite(f) || f <= 0 || f > 100) throw Error("scale: factor " + value + " must be in (0, 100]");
    std::vector<std::string> targets;
    if (key == "legs") targets = {"thigh", "shin", "foot"};
    else if (key == "arms") targets = {"upperarm", "forearm", "hand"};
    else if (key == "all") targets = names;
    else if (std::find(names.begin(), names.end(), key) != names.end()) targets = {key};
    else throw Error("scale: unknown segment \"" + key + "\" (segments: " + valid() + ")");
    for (const auto& t : targets) out[t] = f;
    any = true;
  }
  if (!any) throw Error("scale: empty spec (expected e.g. thigh=1.4,shin=0.8)");
  return out;
}

std::vector<SegmentOfJoint> segments_of_joints(const Skeleton& skeleton, const HumanoidMapping& mapping) {
  const int n = skeleton.joint_count();
  std::vector<SegmentOfJoint> seg(static_cast<std::size_t>(n));
  auto canonical = [&](int j) -> const std::string& { return mapping.canonical_of_joint[static_cast<std::size_t>(j)]; };
  // Segment of the nearest mapped joint at or below j along first children that maps to a segment.
  std::vector<std::string> below(static_cast<std::size_t>(n));
  for (int j = n - 1; j >= 0; --j) {
    const std::string own = canonical(j).empty() ? "" : segment_ending_at(canonical(j));
    if (!own.empty()) {
      below[j] = own;
      continue;
    }
    for (int c : skeleton.children(j))
      if (!below[c].empty()) {
        below[j] = below[c];
        break;
      }
  }
  for (int j = 0; j < n; ++j) {
    if (skeleton.parent(j) >= 0) seg[j].offset_segment = below[j];
    // End sites: by the joint's own canonical name, else its nearest mapped ancestor's.
    int a = j;
    while (a >= 0 && canonical(a).empty()) a = skeleton.parent(a);
    if (a >= 0) seg[j].end_segment = segment_of_end(canonical(a));
  }
  return seg;
}

Skeleton scale_skeleton(const Skeleton& skeleton, const HumanoidMapping& mapping,
                        const std::map<std::string, double>& factors) {
  (void)body_measures(skeleton, mapping);  // throws when not a mapped humanoid
  const auto seg = segments_of_joints(skeleton, mapping);
  auto factor = [&](const std::string& s) {
    const auto it = factors.find(s);
    return it == factors.end() ? 1.0 : it->second;
  };
  std::vector<Joint> joints = skeleton.joints();
  for (std::size_t j = 0; j < joints.size(); ++j) {
    joints[j].offset *= factor(seg[j].offset_segment);
    for (auto& e : joints[j].end_sites) e *= factor(seg[j].end_segment);
  }
  return Skeleton(std::move(joints));
}

}  // namespace vtmotion
