#pragma once
// Body measures (leg length L, body height H: DOMAIN.md section 6) and target bodies made by scaling a
// skeleton's segments by canonical name ("thigh=1.4,shin=0.8").
#include <map>
#include <string>
#include <vector>

#include "vtmotion/humanoid.hpp"
#include "vtmotion/skeleton.hpp"

namespace vtmotion {

// Rest lengths of a mapped humanoid, file units. L: mean over sides of thigh (UpLeg -> Leg) plus shin
// (Leg -> Foot). H: the rest bone lengths summed from an ankle up to the hips and from the hips up to the
// Head (a rest pose that is not a posture still gives it), mean over sides.
struct BodyMeasures {
  double leg_length = 0;   // L
  double body_height = 0;  // H
};
// Throws Error naming the missing canonical joints when legs or head are not mapped.
BodyMeasures body_measures(const Skeleton& skeleton, const HumanoidMapping& mapping);

// Canonical segments a scale spec may name, and the groups: legs = thigh, shin, foot; arms = upperarm,
// forearm, hand; all = every segment.
const std::vector<std::string>& body_segment_names();
// "thigh=1.4,shin=0.8,arms=0.7" -> factor per segment (groups expanded, later entries win). Factors
// must be finite and in (0, 100]. Throws Error on bad text, naming the valid segments.
std::map<std::string, double> parse_scale_spec(const std::string& spec);

// The segment a joint's OFFSET belongs to (the bone from its parent to it), by the canonical names of
// the joint and its nearest mapped descendant: Leg -> thigh, Foot -> shin, ToeBase and toe end ->
// foot, ForeArm -> upperarm, Hand -> forearm, fingers -> hand, UpLeg and hip joints -> hips,
// Shoulder and Arm -> shoulders, Spine* and the base of the neck -> spine, Neck1/Head -> neck; "" for
// the root and joints no segment names. end_segment is the segment of the joint's End Sites.
struct SegmentOfJoint {
  std::string offset_segment;
  std::string end_segment;
};
std::vector<SegmentOfJoint> segments_of_joints(const Skeleton& skeleton, const HumanoidMapping& mapping);

// The skeleton with each joint's OFFSET (and End Sites) multiplied by its segment's factor; channels
// and names unchanged. Throws Error when the skeleton is not a mapped humanoid.
Skeleton scale_skeleton(const Skeleton& skeleton, const HumanoidMapping& mapping,
                        const std::map<std::string, double>& factors);

}  // namespace vtmotion
