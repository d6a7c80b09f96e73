#pragma once
// A filmstrip of stick figures (bones as lines, joints as dots) drawn from forward-kinematics world
// positions: one column per frame, one row per view, one scale for the whole picture.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "vtmotion/motion.hpp"
#include "vtmotion/skeleton.hpp"

namespace vtmotion {

// A view looks along one horizontal axis: front shows (first horizontal axis, up), side shows
// (second horizontal axis, up). With Y up these are X-Y and Z-Y; with Z up, X-Z and Y-Z.
enum class FilmstripView { Front, Side };

// The up axis (0 = X, 1 = Y, 2 = Z). BVH files are Y-up by convention, and a shape rule alone gets
// real files wrong (measured, docs/notes/report.md: a CMU T-pose is 4% wider than tall, a Bandai Namco
// zero pose lies flat along X, a crab is wider than tall), so: Y, unless the rest pose (offsets only,
// end sites included) is at least 1.5 times taller along another axis than along Y and, when
// `posed_extent` (the mean per-frame extent of the posed figure along each axis) is given, the posed
// figure is also at least twice as tall along that axis as along Y.
int up_axis_of(const Skeleton& skeleton, const Eigen::Vector3d* posed_extent = nullptr);
// The two horizontal axes for an up axis: {front, side} = the other two axes in increasing order.
std::array<int, 2> horizontal_axes(int up_axis);

// About `count` evenly spaced frames from the first to the last (all frames when fewer).
std::vector<int> evenly_spaced_frames(int frame_count, int count = 8);

struct FilmstripOptions {
  std::vector<int> frames;                    // frames to draw; empty = evenly_spaced_frames(..., 8)
  std::vector<FilmstripView> views{FilmstripView::Front, FilmstripView::Side};
  std::optional<int> highlight_joint;         // this joint's limb (the joint and its descendants)
  bool end_sites = false;                     // also draw End Site bones
  std::optional<int> up_axis;                 // overrides up_axis_of
  double figure_height_px = 220.0;            // pixels between the floor and the highest point shown
                                              // (less for figures wider than 1.5 times this)
  std::string title;                          // drawn at the top (for example the file name)
  int max_frames = 200;                       // more frames than this is an Error
  // Per column, two lines drawn above it instead of "frame N" and its time (empty = those); a line
  // starting with '!' is drawn in red (the '!' is not shown).
  std::vector<std::array<std::string, 2>> column_labels;
};

// What was drawn, for tests and for the CLI's JSON.
struct Filmstrip {
  std::string svg;
  std::vector<int> frames;
  int up_axis = 1;
  int bones_per_figure = 0;   // lines per stick figure
  int joints_per_figure = 0;  // dots per stick figure
  double floor = 0.0;         // height of the lowest point shown (file units, along the up axis)
  double top = 0.0;           // height of the highest point shown
  double scale_px_per_unit = 0.0;
  double width_px = 0.0, height_px = 0.0;
  int centre_joint = 0;        // the figure is centred horizontally on this joint (see draw_filmstrip)
  // Where the figure of column c, view row r puts world point p: x = cell_center_x[c] +
  // scale * (p[h] - centre_h[r][c]), y = row_floor_y[r] - scale * (p[up] - floor), h the view's axis.
  std::vector<double> cell_center_x;            // per column
  std::vector<double> row_floor_y;              // per view row
  std::vector<std::vector<double>> centre_h;    // [row][column]: centre joint along the view's axis
};

// Draws the filmstrip. Bones: the links from a joint to its parent that have a non-zero length and keep
// it over the shown frames (within 5%): zero-length joints add no line, and neither does a stretching
// link such as a root-motion node's link to the hips (Bandai Namco's joint_Root -> Hips); plus End
// Sites when asked. Joints drawn as dots are the ends of bones. Each figure is centred horizontally
// on the first joint that ends a bone (the hips on humanoids); heights are absolute, so the floor
// line (the lowest drawn point over the shown frames) is shared.
// Throws Error on an empty motion, bad frame numbers or too many frames.
Filmstrip draw_filmstrip(const Skeleton& skeleton, const Motion& motion, const FilmstripOptions& options = {});

}  // namespace vtmotion
