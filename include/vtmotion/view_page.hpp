#pragma once
// A motion viewer page: one self-contained HTML file (no network, opens from file://) that plays several
// motions side by side on one floor grid with three.js, in sync: bones coloured by their joint's state
// against a region model (inside, near the border, outside: the distance `check` uses), planted feet
// marked on the floor, and on hover or click a joint's name, (zeta, omega), its distance to the region
// and a small heat map of the joint with the current point and the trail.
//
// The figures are three.js Bone hierarchies posed every frame from the embedded channels (rotations
// quantised to 0.0001 degrees and positions to a decimal step of about 1e-5 of the body height, delta
// coded as variable-length integers, base64), so the bones' world positions are what three.js computes
// from the file's Euler angles. three.js itself (the npm package `three`, MIT) is read from the
// installed package when the page is made and embedded (without comments, deflated) with its licence
// text; the page needs a browser with DecompressionStream('deflate-raw') (Chromium 103, Firefox 113,
// Safari 16.4).
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "vtmotion/bvh.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/region_model.hpp"

namespace vtmotion {

// A foot joint's contact runs, half-open frame ranges [begin, end) of the motion it is drawn on.
struct ViewContacts {
  std::string joint;  // canonical (LeftFoot, LeftToeBase, RightFoot, RightToeBase) or the rig's own name
  std::vector<std::pair<int, int>> runs;
};

struct ViewMotion {
  std::string name;  // the label over the figure
  MotionFile motion;
  const RigProfile* profile = nullptr;  // force a rig profile (nullptr: the best built-in)
  // Contacts to draw: given (for example from a retarget summary), or, when absent and
  // ViewPageOptions::detect_contacts is set, detected as retarget detects them on a source.
  std::optional<std::vector<ViewContacts>> contacts;
};

struct ViewPageOptions {
  // The three.js npm package folder (the one holding build/three.module.js and LICENSE), or an npm
  // prefix holding node_modules/three. Required.
  std::filesystem::path three_dir;
  const RegionModel* model = nullptr;  // colours, read-out and heat maps; nullptr: none
  FeasibleRegionOptions region;        // how the model's regions are cut (as `check`)
  double near_border_deg = 5.0;        // inside but within this of the border: "near the border"
  bool detect_contacts = true;
  std::string title = "vtmotion view";
  double angle_step_deg = 0.1;  // quantisation of the embedded (zeta, omega) and distances
};

// What the page holds, for the CLI and the tests.
struct ViewPageMotionInfo {
  std::string name;
  int frames = 0;
  int joints = 0;
  double height = 0;         // H, file units (rest)
  double display_scale = 1;  // metres per file unit on the page (a guess from H, see view_page.cpp)
  int up_axis = 1;           // 0 X, 1 Y, 2 Z: turned to three.js's +Y
  int checked_joints = 0;    // joints coloured against the model
  int contact_runs = 0;
  std::string not_coloured;  // why the model gave no colours ("" when it did, or without a model)
};

struct ViewPage {
  std::string html;
  std::vector<ViewPageMotionInfo> motions;
  std::size_t three_bytes = 0;   // embedded three.js (stripped of comments and indentation, deflated, base64)
  std::size_t motion_bytes = 0;  // embedded motion data (base64 and JSON)
};

// The folder of the three package under `dir` (dir itself, or dir/node_modules/three) holding
// build/three.module.js, build/three.core.js and LICENSE; nullopt when neither does.
std::optional<std::filesystem::path> find_three_package(const std::filesystem::path& dir);

// Builds the page. Throws Error when three.js is not found in options.three_dir (naming the folder),
// when there is no motion, or for a motion with no frames. A motion the model cannot be checked on
// (not a humanoid the profiles map) is drawn without colours (ViewPageMotionInfo::not_coloured says why).
ViewPage build_view_page(const std::vector<ViewMotion>& motions, const ViewPageOptions& options);

// Contacts of a motion detected as retarget detects them on its source (foot_contact.hpp: body height
// and up axis from the mapped rest pose, the cgspeed T-pose frame skipped). Throws Error for a rig
// without mapped feet.
std::vector<ViewContacts> detect_view_contacts(const MotionFile& motion, const RigProfile* profile = nullptr);

// JavaScript without comments, indentation and empty lines (strings, template literals and regular
// expressions kept as written; line breaks kept, so semicolon insertion is unchanged). Throws Error on
// an unterminated string, template, comment or regular expression.
std::string strip_javascript(std::string_view source);

// Raw DEFLATE (RFC 1951: one block of fixed Huffman codes, LZ77 over a 32 KiB window), which browsers
// inflate with DecompressionStream('deflate-raw'); the page carries three.js so.
std::string deflate_raw(std::string_view bytes);

// Standard base64 (RFC 4648, with padding).
std::string base64_encode(std::string_view bytes);

}  // namespace vtmotion
