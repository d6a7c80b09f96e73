// vtmotion refs FILE [--json] [--profile NAME|FILE] [--table rule|canonical|analysed]:
// the reference joints (r1, r2, r3) of every analysed joint.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/humanoid_test.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion::cli {
namespace {

int run_refs(const std::vector<std::string>& inputs, bool json, const std::string& profile_arg, const std::string& table) {
  const MotionFile m = load_motion(inputs);
  const Skeleton& sk = m.skeleton;
  RigProfile storage;
  const RigProfile* profile = resolve_profile(profile_arg, storage);
  // The rule works on any skeleton; the canonical tables need a humanoid.
  std::string refusal;
  const HumanoidMapping mapping =
      table == "rule" ? map_humanoid_if_tested(m, profile, refusal) : map_tested_humanoid(m, profile);
  if (!refusal.empty()) std::cerr << "warning: " << refusal << " (joints get no canonical names)\n";
  const std::vector<ReferenceJoints> refs = reference_table(sk, mapping, table);
  auto canon = [&](int j) { return mapping.canonical_of_joint[j]; };
  if (json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& r : refs) {
      nlohmann::json o;
      o["joint"] = sk.joint(r.joint).name;
      o["refs"] = {sk.joint(r.refs[0]).name, sk.joint(r.refs[1]).name, sk.joint(r.refs[2]).name};
      o["buildable"] = r.buildable;
      o["canonical"] = canon(r.joint).empty() ? nlohmann::json(nullptr) : nlohmann::json(canon(r.joint));
      list.push_back(std::move(o));
    }
    std::cout << json_text(list) << "\n";
    return 0;
  }
  std::cout << fmt::format("file     {}\nprofile  {} ({} of 18 paper joints mapped)\ntable    {}\n\n", m.source,
                           mapping.profile.empty() ? "none" : mapping.profile, mapped_paper_joints(mapping), table);
  size_t w = 5, wc = 9;
  for (const auto& r : refs) {
    w = std::max(w, sk.joint(r.joint).name.size());
    for (int k : r.refs) w = std::max(w, sk.joint(k).name.size());
    wc = std::max(wc, canon(r.joint).size());
  }
  std::cout << fmt::format("{:<{}}  {:<{}}  {:<{}}  {:<{}}  {:<{}}  {}\n", "joint", w, "canonical", wc, "r1", w, "r2", w, "r3", w,
                           "kind");
  for (const auto& r : refs)
    std::cout << fmt::format("{:<{}}  {:<{}}  {:<{}}  {:<{}}  {:<{}}  {}\n", sk.joint(r.joint).name, w,
                             canon(r.joint).empty() ? "-" : canon(r.joint), wc, sk.joint(r.refs[0]).name, w,
                             sk.joint(r.refs[1]).name, w, sk.joint(r.refs[2]).name, w,
                             r.buildable ? "buildable" : "verify-only");
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "Print the reference joints r1, r2, r3 of every analysed joint (non-root, non-zero-length, three references "
      "found) and whether it is buildable (all three are ancestors) or verify-only. The paper's 18 joints come "
      "first in the paper's order. Tables: 'rule' (default) is the general rule (DOMAIN.md section 2; on CMU "
      "files exactly the paper's Table I), 'canonical' is Table I mapped through the rig's canonical names (what a "
      "model learned on CMU uses on another rig), 'analysed' is canonical for the paper joints plus the rule for the "
      "others.");
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto json = std::make_shared<bool>(false);
  auto profile = std::make_shared<std::string>();
  auto table = std::make_shared<std::string>("rule");
  add_motion_argument(app, "FILE", *inputs);
  app.add_flag("--json", *json, "print JSON: a list of {joint, refs: [r1, r2, r3], buildable, canonical} (joints named as in the file; canonical is null where unmapped)");
  app.add_option("--profile", *profile, "rig profile: a built-in name (cmu-mb, cmu-asf, cmu-daz, bandai-namco, cc-base, mixamo, generic) or a JSON profile file; default: detected");
  add_table_option(app, *table,
                   "rule (the general rule of DOMAIN section 2), canonical (the default well-conditioned table the "
                   "shipped model uses), paper (the paper's Table I) or analysed (canonical, then the rule for every other joint)");
  run = [=] { return run_refs(*inputs, *json, *profile, *table); };
}
Register reg("refs", setup);

}  // namespace
}  // namespace vtmotion::cli
