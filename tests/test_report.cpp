// Tests of the report writers: SVG helper, filmstrips, heat maps and the HTML index.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "test_data.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/filmstrip.hpp"
#include "vtmotion/heatmap.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/svg.hpp"

namespace {

using namespace vtmotion;

// ---- A tiny XML checker: balanced tags, quoted attributes, no stray '<' or '&' in text. ----
struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::vector<std::string> ancestors;  // names of enclosing elements, outermost first
  std::string text;                    // direct text content (for <text>, <title>, ...)
};

struct XmlDoc {
  bool ok = false;
  std::string error;
  std::vector<XmlElement> elements;
  int count(const std::string& name, const std::string& cls = "") const {
    int n = 0;
    for (const auto& e : elements) {
      if (e.name != name) continue;
      if (!cls.empty()) {
        auto it = e.attrs.find("class");
        if (it == e.attrs.end() || it->second != cls) continue;
      }
      ++n;
    }
    return n;
  }
  std::vector<const XmlElement*> all(const std::string& name, const std::string& cls = "") const {
    std::vector<const XmlElement*> out;
    for (const auto& e : elements) {
      if (e.name != name) continue;
      auto it = e.attrs.find("class");
      if (!cls.empty() && (it == e.attrs.end() || it->second != cls)) continue;
      out.push_back(&e);
    }
    return out;
  }
};

bool entity_ok(const std::string& s, size_t i) {
  for (const char* ent : {"&amp;", "&lt;", "&gt;", "&quot;", "&#39;"})
    if (s.compare(i, std::strlen(ent), ent) == 0) return true;
  return false;
}

XmlDoc parse_xml(const std::string& s) {
  XmlDoc doc;
  std::vector<size_t> stack;  // indices into elements
  size_t i = 0;
  auto fail = [&](const std::string& why) {
    doc.ok = false;
    doc.error = why + " at offset " + std::to_string(i);
    return doc;
  };
  int roots = 0;
  while (i < s.size()) {
    if (s[i] != '<') {
      if (s[i] == '&' && !entity_ok(s, i)) return fail("bare &");
      if (s[i] == '>') return fail("bare >");
      if (!stack.empty()) doc.elements[stack.back()].text += s[i];
      ++i;
      continue;
    }
    if (s.compare(i, 4, "<!--") == 0) {
      const size_t e = s.find("-->", i);
      if (e == std::string::npos) return fail("open comment");
      i = e + 3;
      continue;
    }
    if (s.compare(i, 2, "<!") == 0 || s.compare(i, 2, "<?") == 0) {
      const size_t e = s.find('>', i);
      if (e == std::string::npos) return fail("open declaration");
      i = e + 1;
      continue;
    }
    if (s.compare(i, 2, "</") == 0) {
      size_t e = s.find('>', i);
      if (e == std::string::npos) return fail("open end tag");
      const std::string name = s.substr(i + 2, e - i - 2);
      if (stack.empty() || doc.elements[stack.back()].name != name) return fail("mismatched </" + name + ">");
      stack.pop_back();
      i = e + 1;
      continue;
    }
    // Start tag.
    size_t j = i + 1;
    while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == ':' || s[j] == '-')) ++j;
    XmlElement el;
    el.name = s.substr(i + 1, j - i - 1);
    if (el.name.empty()) return fail("empty tag name");
    for (size_t k : stack) el.ancestors.push_back(doc.elements[k].name);
    bool self_closing = false;
    while (true) {
      while (j < s.size() && std::isspace(static_cast<unsigned char>(s[j]))) ++j;
      if (j >= s.size()) return fail("open start tag");
      if (s[j] == '>') {
        ++j;
        break;
      }
      if (s.compare(j, 2, "/>") == 0) {
        self_closing = true;
        j += 2;
        break;
      }
      size_t a = j;
      while (j < s.size() && s[j] != '=' && !std::isspace(static_cast<unsigned char>(s[j])) && s[j] != '>') ++j;
      const std::string an = s.substr(a, j - a);
      if (an.empty() || j >= s.size() || s[j] != '=' || j + 1 >= s.size() || s[j + 1] != '"')
        return fail("unquoted attribute '" + an + "'");
      const size_t ve = s.find('"', j + 2);
      if (ve == std::string::npos) return fail("open attribute value");
      const std::string v = s.substr(j + 2, ve - j - 2);
      if (v.find('<') != std::string::npos) return fail("< in attribute");
      for (size_t q = 0; q < v.size(); ++q)
        if (v[q] == '&' && !entity_ok(v, q)) return fail("bare & in attribute");
      if (el.attrs.count(an)) return fail("duplicate attribute " + an);
      el.attrs[an] = v;
      j = ve + 1;
    }
    if (stack.empty()) ++roots;
    doc.elements.push_back(el);
    if (!self_closing) stack.push_back(doc.elements.size() - 1);
    i = j;
  }
  if (!stack.empty()) return fail("unclosed <" + doc.elements[stack.back()].name + ">");
  if (roots != 1) return fail("expected one root element, found " + std::to_string(roots));
  doc.ok = true;
  return doc;
}

double num(const XmlElement* e, const char* a) { return std::stod(e->attrs.at(a)); }

TEST(ReportXmlChecker, RejectsBrokenMarkup) {
  EXPECT_TRUE(parse_xml("<svg><g><line x1=\"1\"/></g></svg>").ok);
  EXPECT_FALSE(parse_xml("<svg><g></svg>").ok);
  EXPECT_FALSE(parse_xml("<svg><g></g>").ok);
  EXPECT_FALSE(parse_xml("<svg x=1></svg>").ok);
  EXPECT_FALSE(parse_xml("<svg>a & b</svg>").ok);
  EXPECT_FALSE(parse_xml("<svg></svg><svg></svg>").ok);
}

// ---- svg.hpp ----
TEST(ReportSvg, NumbersAreShortAndNeverNegativeZero) {
  EXPECT_EQ(svg::number(12.0), "12");
  EXPECT_EQ(svg::number(12.34, 1), "12.3");
  EXPECT_EQ(svg::number(3.14159, 2), "3.14");
  EXPECT_EQ(svg::number(-0.04, 1), "0");
  EXPECT_EQ(svg::number(-2.5, 0), "-2");  // round half to even in to_chars
  EXPECT_EQ(svg::number(0.5, 3), "0.5");
  EXPECT_EQ(svg::number(1e6, 1), "1000000");
  EXPECT_EQ(svg::number(std::nan(""), 1), "0");
  EXPECT_EQ(svg::number(-7.25, 1), "-7.2");
}

TEST(ReportSvg, EscapesAndBalances) {
  EXPECT_EQ(svg::escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(svg::hex_colour(255, 0, 16), "#ff0010");
  svg::Writer w(100, 50);
  w.open("g", svg::attr("class", "x&y"));
  w.line(1, 2, 3, 4);
  w.open("g");
  w.text(5, 6, "<Left & Right>");
  EXPECT_THROW({
    svg::Writer w2(1, 1);
    w2.close();
  }, Error);
  const std::string s = w.finish();  // closes both groups
  const XmlDoc d = parse_xml(s);
  ASSERT_TRUE(d.ok) << d.error << "\n" << s;
  EXPECT_EQ(d.count("g"), 2);
  ASSERT_EQ(d.count("text"), 1);
  EXPECT_EQ(d.all("text")[0]->text, "&lt;Left &amp; Right&gt;");
  EXPECT_EQ(d.elements[0].attrs.at("viewBox"), "0 0 100 50");
  const auto* l = d.all("line")[0];
  EXPECT_EQ(num(l, "x1"), 1);
  EXPECT_EQ(num(l, "y2"), 4);
}

// ---- filmstrip ----

// Root "a" (X/Y/Z position, Z rotation) and child "b" 10 units up, with an End Site 5 further up.
MotionFile two_joint_motion() {
  return parse_bvh(
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 4 Xposition Yposition Zposition Zrotation\n"
      "JOINT b\n{\nOFFSET 0 10 0\nCHANNELS 1 Zrotation\nEnd Site\n{\nOFFSET 0 5 0\n}\n}\n}\n"
      "MOTION\nFrames: 3\nFrame Time: 0.5\n"
      "0 0 0 0 0\n"
      "0 0 0 90 0\n"
      "3 4 4 0 0\n",
      "two.bvh");
}

TEST(ReportFilmstrip, EvenlySpacedFrames) {
  EXPECT_EQ(evenly_spaced_frames(344, 8), (std::vector<int>{0, 49, 98, 147, 196, 245, 294, 343}));
  EXPECT_EQ(evenly_spaced_frames(5, 8), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(evenly_spaced_frames(100, 1), (std::vector<int>{0}));
  EXPECT_TRUE(evenly_spaced_frames(0, 8).empty());
}

TEST(ReportFilmstrip, TwoJointCoordinatesWhereExpected) {
  const MotionFile m = two_joint_motion();
  FilmstripOptions o;
  o.frames = {0, 1, 2};
  o.up_axis = 1;
  o.figure_height_px = 140;  // points span heights 0..14 -> 10 px per unit
  const Filmstrip f = draw_filmstrip(m.skeleton, m.motion, o);
  EXPECT_DOUBLE_EQ(f.floor, 0.0);
  EXPECT_DOUBLE_EQ(f.top, 14.0);
  EXPECT_DOUBLE_EQ(f.scale_px_per_unit, 10.0);
  EXPECT_EQ(f.bones_per_figure, 1);
  EXPECT_EQ(f.joints_per_figure, 2);
  const XmlDoc d = parse_xml(f.svg);
  ASSERT_TRUE(d.ok) << d.error;
  EXPECT_EQ(d.count("g", "figure"), 3 * 2);
  const auto bones = d.all("line", "bone");
  ASSERT_EQ(bones.size(), 3u * 2u * 1u);
  // Figure order: row (front, side) then column; each bone from a (parent) to b.
  struct Expect {
    double x1, y1, x2, y2;
  };
  const double cx0 = f.cell_center_x[0], cx1 = f.cell_center_x[1], cx2 = f.cell_center_x[2];
  const double fy = f.row_floor_y[0], sy = f.row_floor_y[1];
  const std::vector<Expect> expect = {
      // front (X right, Y up): frame 0 b straight up; frame 1 rotated 90 about Z -> b at x = -10;
      // frame 2 root at (3, 4, 4), figure centred on the root.
      {cx0, fy, cx0, fy - 100},
      {cx1, fy, cx1 - 100, fy},
      {cx2, fy - 40, cx2, fy - 140},
      // side (Z right, Y up): frame 1's bone lies along X, seen end-on.
      {cx0, sy, cx0, sy - 100},
      {cx1, sy, cx1, sy},
      {cx2, sy - 40, cx2, sy - 140},
  };
  for (size_t k = 0; k < expect.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_NEAR(num(bones[k], "x1"), expect[k].x1, 0.051);
    EXPECT_NEAR(num(bones[k], "y1"), expect[k].y1, 0.051);
    EXPECT_NEAR(num(bones[k], "x2"), expect[k].x2, 0.051);
    EXPECT_NEAR(num(bones[k], "y2"), expect[k].y2, 0.051);
  }
  EXPECT_DOUBLE_EQ(f.centre_h[0][2], 3.0);
  EXPECT_DOUBLE_EQ(f.centre_h[1][2], 4.0);
  // Joint dots and labels: frame number and time (frame 2 at 0.5 s per frame = 1 s).
  EXPECT_EQ(d.count("circle"), 3 * 2 * 2);
  bool label = false, time = false;
  for (const auto* t : d.all("text")) {
    label |= t->text == "frame 2";
    time |= t->text == "1 s";
  }
  EXPECT_TRUE(label);
  EXPECT_TRUE(time);
  // One floor line per figure, all at the floor height of their row.
  const auto floors = d.all("line", "floor");
  ASSERT_EQ(floors.size(), 6u);
  EXPECT_NEAR(num(floors[0], "y1"), fy, 0.051);
  EXPECT_NEAR(num(floors[5], "y1"), sy, 0.051);
}

TEST(ReportFilmstrip, EndSitesAndFloorFromTheLowestPointShown) {
  const MotionFile m = two_joint_motion();
  FilmstripOptions o;
  o.frames = {0, 2};
  o.up_axis = 1;
  o.end_sites = true;
  o.views = {FilmstripView::Front};
  const Filmstrip f = draw_filmstrip(m.skeleton, m.motion, o);
  EXPECT_EQ(f.bones_per_figure, 2);
  EXPECT_DOUBLE_EQ(f.floor, 0.0);  // frame 0's root; frame 2's lowest point is 4
  EXPECT_DOUBLE_EQ(f.top, 19.0);   // frame 2's end site: 4 + 10 + 5
  const XmlDoc d = parse_xml(f.svg);
  ASSERT_TRUE(d.ok) << d.error;
  EXPECT_EQ(d.count("line", "bone"), 2 * 1 * 2);
  // Only frame 2: its lowest point (the root, at height 4) is the floor.
  o.frames = {2};
  EXPECT_DOUBLE_EQ(draw_filmstrip(m.skeleton, m.motion, o).floor, 4.0);
}

TEST(ReportFilmstrip, HighlightColoursTheLimbOnly) {
  // Chain a -> b -> c -> d; highlighting b colours b->c and c->d, not a->b.
  const MotionFile m = parse_bvh(
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n"
      "JOINT b\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\nJOINT c\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n"
      "JOINT d\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\n}\n}\n}\n"
      "MOTION\nFrames: 4\nFrame Time: 0.1\n0 0 0 0 0 0\n0 0 0 10 0 0\n0 0 0 20 0 0\n0 0 0 30 0 0\n",
      "chain.bvh");
  FilmstripOptions o;
  o.highlight_joint = m.skeleton.find("b");
  const Filmstrip f = draw_filmstrip(m.skeleton, m.motion, o);
  EXPECT_EQ(f.frames, (std::vector<int>{0, 1, 2, 3}));
  const XmlDoc d = parse_xml(f.svg);
  ASSERT_TRUE(d.ok) << d.error;
  EXPECT_EQ(d.count("line", "bone"), 4 * 2 * 1);
  EXPECT_EQ(d.count("line", "bone hl"), 4 * 2 * 2);
  EXPECT_EQ(d.count("circle", "joint"), 4 * 2 * 1);     // a
  EXPECT_EQ(d.count("circle", "joint hl"), 4 * 2 * 3);  // b (the limb's own joint), c, d
}

TEST(ReportFilmstrip, UpAxisFromTheRestPose) {
  // T-pose slightly wider than tall: still Y (ties within 10% go to Y).
  const MotionFile t = parse_bvh(
      "HIERARCHY\nROOT h\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "JOINT head\n{\nOFFSET 0 80 0\nCHANNELS 1 Zrotation\nJOINT l\n{\nOFFSET 85 0 0\nCHANNELS 1 Zrotation\nEnd Site\n{\nOFFSET 0 0 0\n}\n}\n"
      "JOINT r\n{\nOFFSET -85 0 0\nCHANNELS 1 Zrotation\nEnd Site\n{\nOFFSET 0 0 0\n}\n}\n}\n"
      "JOINT foot\n{\nOFFSET 0 -80 0\nCHANNELS 1 Zrotation\nEnd Site\n{\nOFFSET 0 0 0\n}\n}\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0 0\n",
      "t.bvh");
  EXPECT_EQ(up_axis_of(t.skeleton), 1);
  // Z-up body: tall along Z, narrow along X and Y.
  const MotionFile z = parse_bvh(
      "HIERARCHY\nROOT h\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "JOINT head\n{\nOFFSET 0 0 80\nCHANNELS 1 Zrotation\nEnd Site\n{\nOFFSET 0 0 10\n}\n}\n"
      "JOINT l\n{\nOFFSET 20 0 -90\nCHANNELS 1 Zrotation\nEnd Site\n{\nOFFSET 0 0 0\n}\n}\n"
      "JOINT r\n{\nOFFSET -20 0 -90\nCHANNELS 1 Zrotation\nEnd Site\n{\nOFFSET 0 0 0\n}\n}\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0\n",
      "z.bvh");
  EXPECT_EQ(up_axis_of(z.skeleton), 2);
  EXPECT_EQ(horizontal_axes(2), (std::array<int, 2>{0, 1}));
  EXPECT_EQ(horizontal_axes(1), (std::array<int, 2>{0, 2}));
  // Every bone along X in the rest pose (as in Bandai Namco files): X, unless the posed figure says
  // otherwise (it must be twice as tall along X as along Y to keep X).
  const MotionFile x = parse_bvh(
      "HIERARCHY\nROOT h\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "JOINT a\n{\nOFFSET 40 0 0\nCHANNELS 1 Zrotation\nEnd Site\n{\nOFFSET 40 0 0\n}\n}\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0\n",
      "x.bvh");
  EXPECT_EQ(up_axis_of(x.skeleton), 0);
  const Eigen::Vector3d standing(40, 130, 60), lying(130, 40, 20), wide(70, 40, 20);
  EXPECT_EQ(up_axis_of(x.skeleton, &standing), 1);
  EXPECT_EQ(up_axis_of(x.skeleton, &lying), 0);
  EXPECT_EQ(up_axis_of(x.skeleton, &wide), 1);  // 70 < 2 * 40
}

TEST(ReportFilmstrip, RejectsBadRequests) {
  const MotionFile m = two_joint_motion();
  FilmstripOptions o;
  o.frames = {0, 3};
  EXPECT_THROW(draw_filmstrip(m.skeleton, m.motion, o), Error);
  o.frames = {-1};
  EXPECT_THROW(draw_filmstrip(m.skeleton, m.motion, o), Error);
  o.frames = std::vector<int>(201, 0);
  EXPECT_THROW(draw_filmstrip(m.skeleton, m.motion, o), Error);
  o.frames = {0};
  o.views.clear();
  EXPECT_THROW(draw_filmstrip(m.skeleton, m.motion, o), Error);
  Motion empty = m.motion;
  empty.frame_count = 0;
  empty.values.clear();
  EXPECT_THROW(draw_filmstrip(m.skeleton, empty, {}), Error);
}

TEST(ReportFilmstrip, CmuWalkHasOneLinePerBonePerFigure) {
  const std::filesystem::path file = testing_data::data_file("cmu-mb/02_01.bvh");  // or examples/, identical
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "shared data not found: " << file;
  const MotionFile m = read_bvh(file);
  const Filmstrip f = draw_filmstrip(m.skeleton, m.motion, {});
  // 31 joints: one root, 10 zero-length (DOMAIN.md section 2), so 20 bones.
  EXPECT_EQ(f.bones_per_figure, 20);
  EXPECT_EQ(f.up_axis, 1);
  EXPECT_EQ(f.frames.size(), 8u);
  const XmlDoc d = parse_xml(f.svg);
  ASSERT_TRUE(d.ok) << d.error;
  EXPECT_EQ(d.count("line", "bone"), 8 * 2 * 20);
  EXPECT_EQ(d.count("g", "figure"), 8 * 2);
  // Upright: in every front figure the head (highest drawn joint) is above the root on screen.
  EXPECT_GT(f.top - f.floor, 0.0);
  EXPECT_LT(f.svg.size(), 200u * 1024u);
}

TEST(ReportFilmstrip, RealRigsAreUprightAndCompact) {
  // All shared files are Y-up (their READMEs); the Bandai Namco zero pose lies along X, the crab and the
  // elephant are wider or longer than tall: the rule must still say Y. Bandai's joint_Root stays at the
  // origin while the character walks away: its link to Hips stretches, so it is not drawn.
  const std::filesystem::path dir = std::filesystem::path(VTMOTION_SHARED_DIR) / "data";
  const std::vector<std::string> files = {"bandai-namco/dataset-1_walk_normal_001.bvh",
                                          "other-rigs/Crabnew_Crab-dance-long.bvh", "other-rigs/Elephant_idle1.bvh",
                                          "other-rigs/Malcolm_Gangnam-Style.bvh", "cmu-ccbase/002_01.bvh"};
  for (const auto& name : files) {
    SCOPED_TRACE(name);
    if (!std::filesystem::exists(dir / name)) GTEST_SKIP() << "shared data not found: " << dir / name;
    const MotionFile m = read_bvh(dir / name);
    const Filmstrip f = draw_filmstrip(m.skeleton, m.motion, {});
    EXPECT_EQ(f.up_axis, 1);
    EXPECT_LT(f.width_px, 3000);
    EXPECT_LT(f.svg.size(), 200u * 1024u);
    EXPECT_TRUE(parse_xml(f.svg).ok);
    if (name.find("bandai") != std::string::npos) {
      EXPECT_EQ(m.skeleton.joint(f.centre_joint).name, "Hips");
      EXPECT_EQ(f.bones_per_figure, m.skeleton.joint_count() - 2);  // every link but joint_Root -> Hips
      EXPECT_NEAR(f.floor, 0.0, 5.0);  // cm: the toes touch y = 0
    }
  }
}

// ---- heat maps ----
TEST(ReportHeatmap, LogColourLevels) {
  EXPECT_EQ(heat_level(0, 1000, 48), -1);
  EXPECT_EQ(heat_level(1000, 1000, 48), 47);
  EXPECT_EQ(heat_level(1, 1, 48), 47);
  // log(1 + 31) / log(1 + 999) = 0.50172 -> floor(24.08) = 24.
  EXPECT_EQ(heat_level(31, 999, 48), 24);
  EXPECT_EQ(heat_level(1, 999, 48), 4);  // log 2 / log 1000 = 0.1003 -> 4.8
  int prev = -1;
  for (std::uint64_t c = 1; c <= 1000; ++c) {
    const int l = heat_level(c, 1000, 48);
    EXPECT_GE(l, prev);
    prev = l;
  }
  const auto cold = heat_colour(0.0), warm = heat_colour(1.0);
  EXPECT_GT(cold[2], cold[0]);  // blue
  EXPECT_GT(warm[0], 150);      // red
  EXPECT_LT(warm[2], 60);
  EXPECT_EQ(heat_colour(-1.0), cold);
  EXPECT_EQ(heat_colour(2.0), warm);
}

std::vector<std::uint8_t> grid(int zb, int nb, std::initializer_list<std::pair<int, int>> cells) {
  std::vector<std::uint8_t> g(static_cast<size_t>(zb) * nb, 0);
  for (auto [z, w] : cells) g[static_cast<size_t>(z) * nb + w] = 1;
  return g;
}

bool has_segment(const std::vector<OutlineSegment>& s, double z0, double w0, double z1, double w1) {
  for (const auto& e : s)
    if (e.zeta0 == z0 && e.omega0 == w0 && e.zeta1 == z1 && e.omega1 == w1) return true;
  return false;
}

TEST(ReportHeatmap, OutlineOfOneCell) {
  const auto s = region_outline(grid(90, 180, {{5, 10}}), 90, 180, 2.0);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_TRUE(has_segment(s, 10, 20, 12, 20));
  EXPECT_TRUE(has_segment(s, 10, 22, 12, 22));
  EXPECT_TRUE(has_segment(s, 10, 20, 10, 22));
  EXPECT_TRUE(has_segment(s, 12, 20, 12, 22));
}

TEST(ReportHeatmap, OutlineMergesRunsAndWrapsOmega) {
  // A band of two zeta rows over every omega: only two long vertical lines, no edge at omega 0/360.
  std::vector<std::uint8_t> band(90 * 180, 0);
  for (int z = 3; z < 5; ++z)
    for (int w = 0; w < 180; ++w) band[z * 180 + w] = 1;
  auto s = region_outline(band, 90, 180, 2.0);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_TRUE(has_segment(s, 6, 0, 6, 360));
  EXPECT_TRUE(has_segment(s, 10, 0, 10, 360));
  // Cells at both ends of omega are one region across the wrap: edges at 2 and 358, none at 0 / 360.
  s = region_outline(grid(90, 180, {{5, 0}, {5, 179}}), 90, 180, 2.0);
  EXPECT_EQ(s.size(), 6u);
  EXPECT_TRUE(has_segment(s, 10, 2, 12, 2));
  EXPECT_TRUE(has_segment(s, 10, 358, 12, 358));
  EXPECT_FALSE(has_segment(s, 10, 0, 12, 0));
  EXPECT_FALSE(has_segment(s, 10, 360, 12, 360));
  // Only the first column: its edge at omega 0 is drawn (the last column is outside).
  s = region_outline(grid(90, 180, {{5, 0}}), 90, 180, 2.0);
  EXPECT_EQ(s.size(), 4u);
  EXPECT_TRUE(has_segment(s, 10, 0, 12, 0));
}

TEST(ReportHeatmap, OutlineAcrossThePole) {
  // Half of the first zeta row (omega 0..180): across zeta = 0 each cell meets the cell half a turn
  // away, which is outside, so the edge on zeta = 0 is drawn for omega 0..180.
  std::vector<std::uint8_t> g(90 * 180, 0);
  for (int w = 0; w < 90; ++w) g[w] = 1;
  const auto s = region_outline(g, 90, 180, 2.0);
  EXPECT_EQ(s.size(), 4u);
  EXPECT_TRUE(has_segment(s, 0, 0, 0, 180));
  EXPECT_TRUE(has_segment(s, 2, 0, 2, 180));
  EXPECT_TRUE(has_segment(s, 0, 0, 2, 0));
  EXPECT_TRUE(has_segment(s, 0, 180, 2, 180));
  // The whole first row: a cap around the pole, bounded by zeta = 2 only.
  for (int w = 0; w < 180; ++w) g[w] = 1;
  const auto cap = region_outline(g, 90, 180, 2.0);
  ASSERT_EQ(cap.size(), 1u);
  EXPECT_TRUE(has_segment(cap, 2, 0, 2, 360));
}

TEST(ReportHeatmap, TrajectoryBreaksWhereOmegaWraps) {
  auto p = split_trajectory({{90, 350}, {92, 10}});
  ASSERT_EQ(p.size(), 2u);
  ASSERT_EQ(p[0].size(), 2u);
  EXPECT_DOUBLE_EQ(p[0][1][0], 91.0);
  EXPECT_DOUBLE_EQ(p[0][1][1], 360.0);
  EXPECT_DOUBLE_EQ(p[1][0][0], 91.0);
  EXPECT_DOUBLE_EQ(p[1][0][1], 0.0);
  EXPECT_DOUBLE_EQ(p[1][1][1], 10.0);
  // Downward through 0: crossing halfway from 10 to -10 (= 350).
  p = split_trajectory({{90, 10}, {94, 350}});
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[0].back()[0], 92.0);
  EXPECT_DOUBLE_EQ(p[0].back()[1], 0.0);
  EXPECT_DOUBLE_EQ(p[1].front()[1], 360.0);
  // NaN breaks; a smooth run stays one piece.
  p = split_trajectory({{1, 1}, {2, std::nan("")}, {3, 3}, {4, 100}, {5, 200}, {6, 300}});
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].size(), 1u);
  EXPECT_EQ(p[1].size(), 4u);
  EXPECT_TRUE(split_trajectory({}).empty());
}

HeatmapInput small_input() {
  HeatmapInput in;
  in.joint = "RightForeArm";
  in.refs = {"RightArm", "Spine1", "Spine"};
  in.counts.assign(90 * 180, 0);
  in.counts[45 * 180 + 90] = 1000;  // zeta 90..92, omega 180..182
  in.counts[45 * 180 + 91] = 1000;  // zeta 90..92, omega 182..184
  for (int z = 10; z < 20; ++z) in.counts[z * 180 + 5] = 7;  // zeta 20..40 at omega 10..12: one run
  in.inside = grid(90, 180, {{45, 90}, {45, 91}});
  in.share_of_square = 2.0 / (90 * 180);
  in.share_of_sphere = 0.000123;
  return in;
}

TEST(ReportHeatmap, CellsMergeIntoRunsAtExpectedPixels) {
  HeatmapInput in = small_input();
  const Heatmap h = draw_heatmap(in);
  EXPECT_EQ(h.max_count, 1000u);
  EXPECT_EQ(h.total, 2070u);
  EXPECT_EQ(h.runs, 3);
  EXPECT_EQ(h.colours_used, 2);
  EXPECT_EQ(h.outline_segments, 4);  // one 2x1 block: two horizontal, two vertical lines
  const XmlDoc d = parse_xml(h.svg);
  ASSERT_TRUE(d.ok) << d.error;
  // Plot area at (58, 52), 2 px per zeta degree, 1 px per omega degree, omega up:
  // the cell zeta 90..92, omega 180..182 spans x 238..242, y 230..232.
  const auto warm = heat_colour(47.5 / 48);
  const auto cool = heat_colour((heat_level(7, 1000, 48) + 0.5) / 48);
  bool warm_found = false, cool_found = false;
  for (const auto* p : d.all("path")) {
    auto fill = p->attrs.find("fill");
    if (fill == p->attrs.end()) continue;
    if (fill->second == svg::hex_colour(warm[0], warm[1], warm[2])) {
      warm_found = true;
      EXPECT_EQ(p->attrs.at("d"), "M238 230h4v2h-4zM238 228h4v2h-4z");
    }
    if (fill->second == svg::hex_colour(cool[0], cool[1], cool[2])) {
      cool_found = true;
      // zeta 20..40 -> x 98..138; omega 10..12 -> y 400..402.
      EXPECT_EQ(p->attrs.at("d"), "M98 400h40v2h-40z");
    }
  }
  EXPECT_TRUE(warm_found);
  EXPECT_TRUE(cool_found);
  ASSERT_EQ(d.count("path", "outline"), 1);
  EXPECT_EQ(d.all("path", "outline")[0]->attrs.at("d"), "M238 232H242M238 228H242M238 232V228M242 232V228");
  // Title with the joint and its references, axis labels, count labels and the shares.
  std::string all_text = "|";
  for (const auto* t : d.all("text")) all_text += t->text + "|";
  EXPECT_NE(all_text.find("|RightForeArm|"), std::string::npos) << all_text;
  EXPECT_NE(all_text.find("r1 RightArm"), std::string::npos);
  EXPECT_NE(all_text.find("r3 Spine|"), std::string::npos);
  EXPECT_NE(all_text.find("|0|30|60|90|120|150|180|"), std::string::npos) << all_text;
  EXPECT_NE(all_text.find("|360|"), std::string::npos);
  EXPECT_NE(all_text.find("|1000|"), std::string::npos);  // colour bar maximum
  EXPECT_NE(all_text.find("|10|"), std::string::npos);    // a decade below it
  EXPECT_NE(all_text.find("0.01% of square"), std::string::npos) << all_text;
  EXPECT_NE(all_text.find("0.01% of sphere"), std::string::npos);
  EXPECT_EQ(d.count("path", "trajectory"), 0);
}

TEST(ReportHeatmap, TrajectoryOverlay) {
  HeatmapInput in = small_input();
  in.trajectory = {{90, 350}, {92, 10}, {std::nan(""), 5}, {100, 20}, {101, 22}};
  in.trajectory_label = "walk.bvh";
  const Heatmap h = draw_heatmap(in);
  EXPECT_EQ(h.trajectory_pieces, 3);
  const XmlDoc d = parse_xml(h.svg);
  ASSERT_TRUE(d.ok) << d.error;
  ASSERT_EQ(d.count("path", "trajectory"), 1);
  const std::string path = d.all("path", "trajectory")[0]->attrs.at("d");
  // (90, 350) -> (238, 62); crossing at (91, 360) -> (240, 52); restart at (91, 0) -> (240, 412).
  EXPECT_EQ(path.rfind("M238 62L240 52M240 412L242 402M258 392L260 390", 0), 0u) << path;
  // Empty histogram: all white, no colour paths, still a valid picture.
  HeatmapInput empty = small_input();
  std::fill(empty.counts.begin(), empty.counts.end(), 0);
  const Heatmap e = draw_heatmap(empty);
  EXPECT_EQ(e.runs, 0);
  EXPECT_EQ(e.colours_used, 0);
  EXPECT_TRUE(parse_xml(e.svg).ok);
}

TEST(ReportHeatmap, SmoothHistogramStaysCompact) {
  HeatmapInput in;
  in.joint = "Head";
  in.counts.assign(90 * 180, 0);
  in.inside.assign(90 * 180, 0);
  for (int z = 0; z < 90; ++z)
    for (int w = 0; w < 180; ++w) {
      const double dz = z * 2 + 1 - 150, dw = w * 2 + 1 - 180;
      const double e = std::exp(-(dz * dz / (2 * 20 * 20) + dw * dw / (2 * 60 * 60)));
      in.counts[z * 180 + w] = static_cast<std::uint64_t>(1e6 * e);
      in.inside[z * 180 + w] = e > 0.01;
    }
  const Heatmap h = draw_heatmap(in);
  EXPECT_LT(h.svg.size(), 120u * 1024u);
  EXPECT_LT(h.runs, 90 * 180 / 2);  // log levels change every few cells of a Gaussian
  EXPECT_GT(h.outline_segments, 4);
  EXPECT_TRUE(parse_xml(h.svg).ok);
}

TEST(ReportHeatmap, RejectsMismatchedGrids) {
  HeatmapInput in = small_input();
  in.counts.pop_back();
  EXPECT_THROW(draw_heatmap(in), Error);
  in = small_input();
  in.inside.resize(10);
  EXPECT_THROW(draw_heatmap(in), Error);
  in = small_input();
  in.bin_deg = 0;
  EXPECT_THROW(draw_heatmap(in), Error);
}

TEST(ReportHeatmap, IndexPageListsJointsInOrder) {
  EXPECT_EQ(heatmap_file_name("Head"), "Head.svg");
  EXPECT_EQ(heatmap_file_name("mixamorig:Left Arm"), "mixamorig_Left_Arm.svg");
  std::vector<HeatmapIndexEntry> entries = {
      {"Head", "Head.svg", {"Neck", "Spine1", "Spine"}, true, 100, 0.34, 0.3},
      {"Spine", "Spine.svg", {"Hips", "RightUpLeg", "RightLeg"}, false, 100, std::nullopt, std::nullopt},
      {"A&B", "A_B.svg", {"", "", ""}, true, 0, std::nullopt, std::nullopt},
  };
  const std::string html = heatmap_index_html("Feasible <regions>", {"Table I & notes"}, entries);
  const XmlDoc d = parse_xml(html);
  ASSERT_TRUE(d.ok) << d.error;
  const auto imgs = d.all("img");
  ASSERT_EQ(imgs.size(), 3u);
  EXPECT_EQ(imgs[0]->attrs.at("src"), "Head.svg");
  EXPECT_EQ(imgs[1]->attrs.at("src"), "Spine.svg");
  EXPECT_NE(html.find("34% of square, 30% of sphere"), std::string::npos);
  EXPECT_NE(html.find("verify-only"), std::string::npos);
  EXPECT_NE(html.find("Feasible &lt;regions&gt;"), std::string::npos);
  EXPECT_NE(html.find("A&amp;B"), std::string::npos);
}

// ---- the CLI: vtmotion render / plot as separate processes ----
namespace fs = std::filesystem;

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class ReportCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vtmotion-report-test-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Runs `vtmotion ARGS`; returns the exit code, stdout in out.
  int run(const std::string& args, std::string& out) const {
    const std::string cmd = quote(VTMOTION_CLI) + " " + args + " 2>" + quote((dir_ / "stderr.txt").string());
    out.clear();
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return -1;
    char buf[65536];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    const int st = ::pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  std::string err() const { return read_text_file(dir_ / "stderr.txt"); }
  fs::path dir_;
};

TEST_F(ReportCli, RenderWritesAFilmstripAndRejectsBadArguments) {
  const fs::path bvh = dir_ / "two.bvh";
  const MotionFile m = two_joint_motion();
  write_text_file_atomic(bvh, write_bvh(m.skeleton, m.motion));
  std::string out;
  ASSERT_EQ(run("render " + quote(bvh.string()) + " -o " + quote((dir_ / "f.svg").string()) + " --frames 0:3:2 --json", out), 0)
      << err();
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["frames"], nlohmann::json::array({0, 2}));
  EXPECT_EQ(j["bones_per_figure"], 1);
  const XmlDoc d = parse_xml(read_text_file(dir_ / "f.svg"));
  ASSERT_TRUE(d.ok) << d.error;
  EXPECT_EQ(d.count("line", "bone"), 2 * 2);
  EXPECT_NE(run("render " + quote(bvh.string()) + " -o " + quote((dir_ / "g.svg").string()) + " --highlight nope", out), 0);
  EXPECT_NE(err().find("no joint named 'nope'"), std::string::npos) << err();
  EXPECT_NE(run("render " + quote(bvh.string()) + " -o " + quote((dir_ / "g.svg").string()) + " --views top", out), 0);
  EXPECT_NE(run("render " + quote(bvh.string()) + " -o " + quote((dir_ / "g.svg").string()) + " --frames 0:9", out), 0);
  EXPECT_FALSE(fs::exists(dir_ / "g.svg"));
}

// A hand-made model: LeftForeArm (a blob around zeta 120, omega 40), Head, and a non-paper joint, in
// that model order; the index must show the paper's joints first in the paper's order.
RegionModel hand_made_model() {
  RegionModel model(2.0);
  model.profile = "cmu-mb";
  model.provenance.frames = 1000;
  JointHistogram& fa = model.get_or_add("LeftForeArm", {"LeftArm", "Spine1", "Spine"}, true);
  for (int z = 55; z < 65; ++z)
    for (int w = 15; w < 25; ++w) fa.counts[z * 180 + w] = 10;
  JointHistogram& head = model.get_or_add("Head", {"Neck", "Spine1", "Spine"}, true);
  head.counts[88 * 180 + 90] = 990;
  model.get_or_add("LeftHandThumb", {"LeftHand", "LeftForeArm", "LeftArm"}, true);
  return model;
}

TEST_F(ReportCli, PlotWritesOneHeatMapPerJointAndAnIndexInPaperOrder) {
  const fs::path model = dir_ / "model.json";
  write_region_model(hand_made_model(), model);
  std::string out;
  ASSERT_EQ(run("plot " + quote(model.string()) + " -o " + quote((dir_ / "plots").string()) + " --json", out), 0) << err();
  const auto j = nlohmann::json::parse(out);
  ASSERT_EQ(j["joints"].size(), 3u);
  EXPECT_EQ(j["joints"][0]["joint"], "Head");
  EXPECT_EQ(j["joints"][1]["joint"], "LeftForeArm");
  EXPECT_EQ(j["joints"][2]["joint"], "LeftHandThumb");
  EXPECT_TRUE(j["joints"][2]["share_of_square"].is_null());  // no counts, no region
  // 100 cells of 16200 hold LeftForeArm's counts; smoothing spreads them a little.
  const double sq = j["joints"][1]["share_of_square"];
  EXPECT_GT(sq, 90.0 / 16200);
  EXPECT_LT(sq, 400.0 / 16200);
  for (const char* f : {"Head.svg", "LeftForeArm.svg", "LeftHandThumb.svg"}) {
    SCOPED_TRACE(f);
    const XmlDoc d = parse_xml(read_text_file(dir_ / "plots" / f));
    ASSERT_TRUE(d.ok) << d.error;
  }
  const XmlDoc fa = parse_xml(read_text_file(dir_ / "plots/LeftForeArm.svg"));
  EXPECT_EQ(fa.count("path", "outline"), 1);
  const XmlDoc idx = parse_xml(read_text_file(dir_ / "plots/index.html"));
  ASSERT_TRUE(idx.ok) << idx.error;
  const auto imgs = idx.all("img");
  ASSERT_EQ(imgs.size(), 3u);
  EXPECT_EQ(imgs[0]->attrs.at("src"), "Head.svg");
  EXPECT_EQ(imgs[1]->attrs.at("src"), "LeftForeArm.svg");
  // --joints picks and orders; an unknown joint is an error.
  ASSERT_EQ(run("plot " + quote(model.string()) + " -o " + quote((dir_ / "two").string()) + " --joints LeftForeArm --json", out), 0);
  EXPECT_EQ(nlohmann::json::parse(out)["joints"].size(), 1u);
  EXPECT_NE(run("plot " + quote(model.string()) + " -o " + quote((dir_ / "bad").string()) + " --joints Tail", out), 0);
  EXPECT_NE(err().find("no joint 'Tail'"), std::string::npos) << err();
  EXPECT_NE(run("plot " + quote((dir_ / "missing.json").string()) + " -o " + quote((dir_ / "bad").string()), out), 0);
}

TEST_F(ReportCli, PlotOverlaysAMotionsTrajectory) {
  const fs::path bvh = testing_data::data_file("cmu-mb/02_01.bvh");  // or examples/02_01.bvh, identical
  if (!fs::exists(bvh)) GTEST_SKIP() << "shared data not found: " << bvh;
  const fs::path model = dir_ / "model.json";
  write_region_model(hand_made_model(), model);
  std::string out;
  ASSERT_EQ(run("plot " + quote(model.string()) + " -o " + quote((dir_ / "plots").string()) + " --overlay " +
                    quote(bvh.string()) + " --json",
                out),
            0)
      << err();
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["joints"][0]["overlay_frames"], 344);  // Head
  EXPECT_EQ(j["joints"][1]["overlay_frames"], 344);  // LeftForeArm
  const XmlDoc d = parse_xml(read_text_file(dir_ / "plots/LeftForeArm.svg"));
  ASSERT_TRUE(d.ok) << d.error;
  EXPECT_EQ(d.count("path", "trajectory"), 1);
}

}  // namespace
