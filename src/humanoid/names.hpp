#pragma once
// Internal: splitting joint names into prefix, side and stem for matching (see humanoid.cpp).
#include <string>
#include <string_view>
#include <vector>

#include "vtmotion/humanoid.hpp"

namespace vtmotion::detail {

struct NameParts {
  std::string prefix;  // stripped prefix as written ("mixamorig:", "CC_Base_", "")
  std::string key;     // lower case, separators removed, prefix stripped ("leftupleg")
  Side side = Side::none;
  std::string stem;    // key without the side token ("upleg"); equals key when side is none
};

NameParts split_name(std::string_view name);

// True when two names denote the same joint: equal keys, or the same side and stem.
bool same_joint_name(const NameParts& a, const NameParts& b);

}  // namespace vtmotion::detail
