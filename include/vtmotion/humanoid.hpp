#pragma once
// Canonical humanoid joint names and rig profiles that map a skeleton's joints onto them.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vtmotion/skeleton.hpp"

namespace vtmotion {

// The paper's 18 analysed joints, in the order its figures show them (Head first, toes last).
const std::vector<std::string>& paper_joint_order();
// The whole canonical vocabulary: the paper's joints plus the extras rigs commonly have
// (Hips, LeftShoulder, RightShoulder, fingers, ...). Paper joints come first.
const std::vector<std::string>& canonical_joint_names();

// A reference-table override: joint -> (r1, r2, r3), all canonical names.
struct ReferenceOverride {
  std::string joint;
  std::array<std::string, 3> refs;
};

struct RigProfile {
  std::string name;  // "cmu-mb", "cmu-asf", "cmu-daz", "bandai-namco", "cc-base", "mixamo", or a file's
  // canonical name -> the rig's joint name (after prefix stripping); several candidates allowed in order.
  std::vector<std::pair<std::string, std::vector<std::string>>> joints;
  std::vector<ReferenceOverride> reference_overrides;  // optional: replaces the rule for these joints
};

const std::vector<RigProfile>& builtin_profiles();
// Reads a mapping/profile file (JSON: {"name": ..., "joints": {"Hips": "pelvis", ...},
// "references": {"Spine": ["Hips", "RightUpLeg", "RightLeg"], ...}}). Throws ParseError.
RigProfile read_profile(const std::filesystem::path& path);

// The mapping of one skeleton's joints to canonical names.
struct HumanoidMapping {
  std::string profile;                       // the profile used ("" if none matched)
  std::string prefix;                        // a stripped name prefix such as "mixamorig:"
  std::vector<std::string> canonical_of_joint;  // per skeleton joint, "" if unmapped
  std::optional<int> joint_of(std::string_view canonical) const;
  const RigProfile* rig = nullptr;           // the matched profile (owned by builtin_profiles or caller)
};

// Picks the built-in profile that maps the most paper joints (name comparison after stripping
// prefixes such as "mixamorig:", "Beta:", "CC_Base_", case and '_'/' '/'.' insensitive, with left/right
// spellings L/R, Left/Right, l/r, _L/_R, .L/.R recognised), or uses `profile` when given.
HumanoidMapping map_humanoid(const Skeleton& skeleton, const RigProfile* profile = nullptr);


// ---- Additions (helper `vt`) ----

// Which side of the body a joint name reads as (Left/Right, L/R, l/r prefixes, _L/_R/.L/.R suffixes,
// after prefixes such as "mixamorig:" or "CC_Base_" are stripped). Names such as "lfemur" (a single
// lower-case letter glued to a lower-case word) are not recognised here.
enum class Side : unsigned char { none, left, right };
Side side_of_name(std::string_view name);
// "LeftArm" <-> "RightArm" for canonical names; other names are returned unchanged.
std::string mirrored_canonical(std::string_view canonical);
bool is_paper_joint(std::string_view canonical);

// A joint is zero-length (shares its parent's position; never analysed, never a reference) when it
// is not a root and |offset| <= kZeroLengthRelative * skeleton.rest_height() (or exactly 0). The
// tolerance is relative so that exporters' rounding noise (CC_Base twist bones: up to 2e-4 cm on a
// rig of rest extent 132 cm, 1.5e-6 relative) counts as zero, while the shortest real bones in the
// shared data (CC_Base_Teeth01 1.7e-3, fingers 1.2e-2 relative) are far above.
inline constexpr double kZeroLengthRelative = 1e-4;
double zero_length_tolerance(const Skeleton& skeleton);
bool is_zero_length(const Skeleton& skeleton, int joint, double tolerance);
// Per joint: true when zero-length (roots are never zero-length).
std::vector<bool> zero_length_joints(const Skeleton& skeleton);

// The child a joint's bone points to (DOMAIN.md sections 4 and 6), among the canonical names of its
// mapped children; never dependent on the order a file lists them in. A child on no side first (the spine's
// next joint before the shoulders, the hips' spine before the thighs); for a joint on a side, the fingers in
// the order middle, index, finger base, ring, little, thumb (a hand points to its middle or index finger's
// first joint), then the other children by canonical name; a joint on no side whose children are all on a
// side (a chest carrying only the two shoulders) has none unless it has one child. Ties among children on
// no side go by canonical name. Returns an index into `children`, or -1.
int preferred_bone_child(std::string_view joint, const std::vector<std::string>& children);

// The built-in profile of that name ("cmu-mb", ...) or nullptr.
const RigProfile* find_builtin_profile(std::string_view name);
// Parses a profile from JSON text (format as read_profile). Throws ParseError.
RigProfile parse_profile(const std::string& json_text, const std::string& file_name);
// Number of the paper's 18 joints the mapping covers.
int mapped_paper_joints(const HumanoidMapping& mapping);
// Per-joint display names: the canonical name where mapped, else the joint's own name.
std::vector<std::string> joint_labels(const Skeleton& skeleton, const HumanoidMapping* mapping);

}  // namespace vtmotion
