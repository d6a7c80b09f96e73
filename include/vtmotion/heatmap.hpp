#pragma once
// Heat maps of one joint's (zeta, omega) histogram as SVG (the paper's Figs. 2, 3 and 5): zeta on x
// (0..180), omega on y (0..360, increasing upward), log colour scale (warm = frequent, white = never
// seen), the feasible region's outline and optionally one motion's trajectory; and an HTML index.
// Works on plain data so that it needs no model file: the CLI fills HeatmapInput from a RegionModel.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vtmotion {

// A further trajectory drawn over the heat map (for comparing motions on one joint).
struct HeatmapTrajectory {
  std::string label;
  std::string colour = "#1f3fbf";                 // "#rrggbb"
  std::vector<std::array<double, 2>> points;      // (zeta, omega) in degrees, NaN breaks the line
};

// One numbered point: a red dot, filled (for example inside the region) or an open ring (outside).
struct HeatmapMarker {
  double zeta_deg = 0, omega_deg = 0;  // a NaN in either: not drawn
  std::string label;                   // drawn beside the dot ("1", "2", ...)
  bool filled = true;
};

struct HeatmapInput {
  std::string joint;
  std::array<std::string, 3> refs;  // r1, r2, r3 (empty strings are left out of the title)
  bool buildable = true;            // false adds "verify-only" to the title
  double bin_deg = 2.0;
  int zeta_bins = 90, omega_bins = 180;
  std::vector<std::uint64_t> counts;  // zeta_bins * omega_bins, counts[z * omega_bins + w]
  std::vector<std::uint8_t> inside;   // same layout, the feasible cells; empty = no outline
  // The region's core before its tolerance widened it (same layout): when given and different from
  // `inside`, the core is outlined solid, the widened region dashed and the band between them shaded.
  std::vector<std::uint8_t> core_inside;
  std::string tolerance_label;        // e.g. "tolerance 4 deg zeta, 30 deg omega", shown in the caption
  std::optional<double> share_of_square, share_of_sphere;  // shown under the plot, in [0, 1]
  std::optional<double> mass;                              // the kept mass share, for the caption
  // (zeta, omega) in degrees, in time order; a NaN in either breaks the line.
  std::vector<std::array<double, 2>> trajectory;
  std::string trajectory_label;  // for example the motion's file name
  // More trajectories, drawn after `trajectory` in their own colours, each with a key line under the plot.
  std::vector<HeatmapTrajectory> more_trajectories;
  // Numbered points drawn over everything (the paper's Fig. 5 red dots), joined in order by straight
  // lines as given (omega in [0, 360] is not wrapped: a sweep's line does not), with `markers_label` as
  // their key under the plot.
  std::vector<HeatmapMarker> markers;
  std::string markers_label;
};

struct HeatmapOptions {
  double px_per_zeta_deg = 2.0;   // plot width = 180 * this
  double px_per_omega_deg = 1.0;  // plot height = 360 * this
  int colour_levels = 48;         // the log scale is quantised so equal neighbours merge into one run
};

// Summary of what was drawn (for tests and the CLI).
struct Heatmap {
  std::string svg;
  std::uint64_t max_count = 0, total = 0;
  int runs = 0;              // merged equal-colour runs along zeta (one path segment each)
  int colours_used = 0;      // distinct colour levels (one <path> each)
  int outline_segments = 0;  // merged straight pieces of the outline (of the core when there is a band)
  bool tolerance_band = false;  // a tolerance band was drawn
  int trajectory_pieces = 0;
  int markers_drawn = 0;  // markers with finite coordinates
};

// The colour scale: level -1 (white) for 0, else floor(levels * log(1 + c) / log(1 + max)) clamped to
// levels - 1, so the most frequent cell gets the warmest level and a single count the coolest.
int heat_level(std::uint64_t count, std::uint64_t max_count, int levels);
// Blue (t = 0) over cyan, green and yellow to red (t = 1); t is clamped.
std::array<std::uint8_t, 3> heat_colour(double t);

// A straight piece of the boundary between inside and outside cells, in degrees on the grid lines.
struct OutlineSegment {
  double zeta0, omega0, zeta1, omega1;
};
// Boundary edges between inside and outside cells, merged into maximal straight pieces. omega wraps:
// an inside cell of the first column whose neighbour in the last column is outside gets an edge at
// omega = 0 (and likewise at 360). Across zeta = 0 and 180 (a pole) a cell's neighbour is the cell of
// the same row half a turn away in omega (when the omega bin count is even; else no edge is drawn).
std::vector<OutlineSegment> region_outline(const std::vector<std::uint8_t>& inside, int zeta_bins, int omega_bins,
                                           double bin_deg);

// Splits a (zeta, omega) trajectory into drawable pieces: at NaN, and where omega wraps (a step of more
// than 180 degrees), the piece is ended on the plot border at the interpolated crossing and the next
// starts on the opposite border.
std::vector<std::vector<std::array<double, 2>>> split_trajectory(const std::vector<std::array<double, 2>>& zeta_omega_deg);

// Draws one joint's heat map. Throws Error when counts/inside do not match the bin counts.
Heatmap draw_heatmap(const HeatmapInput& input, const HeatmapOptions& options = {});

// A file name for a joint's picture: letters, digits, '-' and '_' kept, others replaced by '_', + ".svg".
std::string heatmap_file_name(const std::string& joint);

struct HeatmapIndexEntry {
  std::string joint;
  std::string file;  // relative path of the SVG
  std::array<std::string, 3> refs;
  bool buildable = true;
  std::uint64_t total = 0;
  std::optional<double> share_of_square, share_of_sphere;
};
// An HTML page showing all pictures in the given order with the feasible shares under each; `notes`
// are paragraphs of plain text shown above the grid.
std::string heatmap_index_html(const std::string& title, const std::vector<std::string>& notes,
                               const std::vector<HeatmapIndexEntry>& entries);

}  // namespace vtmotion
