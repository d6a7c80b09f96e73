// Validation of learned feasible regions: held-out subjects, random postures, region sizes, symmetry.
#include "report/number_text.hpp"
#include "vtmotion/validate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>

#include "core/json_text.hpp"
#include "vtmotion/error.hpp"

namespace vtmotion {

namespace {

using report_detail::fixed;
using report_detail::percent;
std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}
double share(std::uint64_t part, std::uint64_t whole) { return whole ? double(part) / double(whole) : 0.0; }

// Adds one check of a motion to the per-joint counts (inside = frames - outside - undefined).
void accumulate(const CheckResult& check, std::vector<JointValidation>& joints, bool test, std::uint64_t& body_frames,
                std::uint64_t& body_inside) {
  for (const JointCheck& jc : check.joints) {
    auto it = std::find_if(joints.begin(), joints.end(), [&](const JointValidation& j) { return j.joint == jc.joint; });
    if (it == joints.end()) continue;
    const std::uint64_t defined = static_cast<std::uint64_t>(jc.frames - jc.undefined_frames);
    const std::uint64_t inside = static_cast<std::uint64_t>(jc.frames - jc.undefined_frames - jc.outside_frames);
    if (test) {
      it->test_frames += defined;
      it->test_inside += inside;
      it->test_undefined += static_cast<std::uint64_t>(jc.undefined_frames);
    } else {
      it->random_frames += defined;
      it->random_inside += inside;
    }
  }
  body_frames += static_cast<std::uint64_t>(check.frames);
  body_inside += static_cast<std::uint64_t>(check.frames - check.frames_outside);
}

}  // namespace

std::string cmu_subject(const std::filesystem::path& file) {
  const std::string name = file.filename().string();
  const auto p = name.find('_');
  return p == std::string::npos ? std::string() : name.substr(0, p);
}

std::vector<MotionInput> select_subjects(const std::vector<MotionInput>& inputs, const std::vector<std::string>& subjects) {
  std::vector<MotionInput> out;
  for (const auto& in : inputs)
    if (subjects.empty() || std::find(subjects.begin(), subjects.end(), cmu_subject(in.motion)) != subjects.end())
      out.push_back(in);
  return out;
}

double pearson_correlation(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.empty()) throw Error("correlation of vectors of different or zero length");
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  if (!(saa > 0.0) || !(sbb > 0.0)) return 0.0;
  return sab / std::sqrt(saa * sbb);
}

ValidationReport validate_regions(const std::vector<MotionInput>& train, const std::vector<MotionInput>& test,
                                  const ValidationOptions& options) {
  if (train.empty()) throw Error("validate: no training motions");
  if (test.empty()) throw Error("validate: no test motions");
  if (options.random_postures < 0) throw Error("validate: the number of random postures must be >= 0");
  ValidationReport report;
  report.random_postures = options.random_postures;
  report.seed = options.seed;
  report.bin_deg = options.bin_deg;
  report.mass = options.region.mass;
  report.smoothing_deg = options.region.smoothing_deg;
  for (const auto* list : {&train, &test}) {
    std::vector<std::string>& subjects = list == &train ? report.train_subjects : report.test_subjects;
    for (const auto& in : *list) {
      const std::string s = cmu_subject(in.motion);
      if (std::find(subjects.begin(), subjects.end(), s) == subjects.end()) subjects.push_back(s);
    }
  }

  LearnOptions learn;
  learn.bin_deg = options.bin_deg;
  learn.threads = options.threads;
  learn.table = options.table;
  LearnResult learned = learn_regions(train, learn);
  const RegionModel& model = learned.model;
  if (model.joints.empty() || learned.files_ok == 0)
    throw Error("validate: nothing could be learned from the training motions" +
                (learned.failures.empty() ? std::string() : " (" + learned.failures[0].error + ")"));
  report.train_files = learned.files_ok;
  report.train_files_failed = learned.files_failed;
  report.train_frames = learned.frames;

  const FeasibleRegions regions = build_feasible_regions(model, options.region);
  for (size_t k = 0; k < regions.joints.size(); ++k) {
    JointValidation j;
    j.joint = regions.joints[k];
    j.share_of_square = regions.regions[k].share_of_square();
    j.share_of_sphere = regions.regions[k].share_of_sphere();
    if (j.joint.rfind("Left", 0) == 0) {
      const std::string twin = "Right" + j.joint.substr(4);
      const JointHistogram* l = model.find(j.joint);
      const JointHistogram* r = model.find(twin);
      if (l && r && l->total() > 0 && r->total() > 0) {
        const int zb = model.zeta_bins(), ob = model.omega_bins();
        std::vector<double> a(l->counts.begin(), l->counts.end()), same(r->counts.begin(), r->counts.end());
        std::vector<double> mirrored(same.size());
        for (int z = 0; z < zb; ++z)
          for (int w = 0; w < ob; ++w) mirrored[z * ob + w] = same[z * ob + (ob - 1 - w)];
        j.twin = twin;
        j.correlation_mirrored = pearson_correlation(a, mirrored);
        j.correlation_unmirrored = pearson_correlation(a, same);
        const FeasibleRegion* lr = regions.find(j.joint);
        const FeasibleRegion* rr = regions.find(twin);
        if (lr && rr) {
          const std::vector<double>& ls = lr->smoothed();
          const std::vector<double>& rs = rr->smoothed();
          std::vector<double> rm(rs.size());
          for (int z = 0; z < zb; ++z)
            for (int w = 0; w < ob; ++w) rm[z * ob + w] = rs[z * ob + (ob - 1 - w)];
          j.smoothed_correlation_mirrored = pearson_correlation(ls, rm);
          j.smoothed_correlation_unmirrored = pearson_correlation(ls, rs);
        }
      }
    }
    report.joints.push_back(std::move(j));
  }

  // Held-out motions.
  std::optional<Skeleton> random_skeleton;
  CheckOptions check_options;
  check_options.region = options.region;
  check_options.worst = 0;
  for (const auto& in : test) {
    MotionFile m;
    try {
      m = load_motion_input(in);
    } catch (const std::exception&) {
      ++report.test_files_failed;
      continue;
    }
    CheckResult check;
    try {
      check = check_motion(m, model, regions, check_options);
    } catch (const Error&) {
      ++report.test_files_failed;
      continue;
    }
    accumulate(check, report.joints, true, report.test_body_frames, report.test_body_inside);
    ++report.test_files;
    report.test_frames += static_cast<std::uint64_t>(m.motion.frame_count);
    if (!random_skeleton) {
      random_skeleton = m.skeleton;
      report.random_skeleton = in.motion.string();
    }
  }
  if (report.test_files == 0) throw Error("validate: no test motion could be checked");

  // Random postures: uniform Euler angles on every non-root rotation channel; position channels at rest.
  if (options.random_postures > 0) {
    const MotionFile random = random_euler_postures(*random_skeleton, options.random_postures, options.seed);
    check_options.humanoid_test = false;  // the skeleton of a test motion that passed it; random frames are no posture
    const CheckResult check = check_motion(random, model, regions, check_options);
    accumulate(check, report.joints, false, report.random_body_frames, report.random_body_inside);
  }

  for (const auto& j : report.joints) {
    report.test_joint_frames += j.test_frames;
    report.test_joint_inside += j.test_inside;
    report.random_joint_frames += j.random_frames;
    report.random_joint_inside += j.random_inside;
  }
  return report;
}

namespace {

struct Row {
  std::vector<std::string> cells;
};

std::vector<std::string> header() {
  return {"joint", "held-out inside", "random inside", "share of square", "share of sphere",
          "L-R corr. mirrored / unmirrored", "smoothed: mirrored / unmirrored"};
}

std::vector<Row> rows(const ValidationReport& r) {
  std::vector<Row> out;
  for (const auto& j : r.joints) {
    Row row;
    row.cells = {j.joint,
                 percent(j.test_inside_share()),
                 r.random_postures ? percent(j.random_inside_share()) : "-",
                 percent(j.share_of_square, 1),
                 percent(j.share_of_sphere, 1),
                 j.twin.empty() ? "" : fixed(j.correlation_mirrored, 2) + " / " + fixed(j.correlation_unmirrored, 2),
                 j.twin.empty() ? "" : fixed(j.smoothed_correlation_mirrored, 2) + " / " + fixed(j.smoothed_correlation_unmirrored, 2)};
    out.push_back(row);
  }
  Row all;
  all.cells = {"all joints (joint-frames)", percent(share(r.test_joint_inside, r.test_joint_frames)),
               r.random_postures ? percent(share(r.random_joint_inside, r.random_joint_frames)) : "-", "", "", "", ""};
  out.push_back(all);
  Row body;
  body.cells = {"whole body (frames)", percent(share(r.test_body_inside, r.test_body_frames)),
                r.random_postures ? percent(share(r.random_body_inside, r.random_body_frames), 4) : "-", "", "", "", ""};
  out.push_back(body);
  return out;
}

std::string summary(const ValidationReport& r, const char* bullet) {
  std::string s;
  s += std::string(bullet) + "training subjects: " + join(r.train_subjects, " ") + " (" + std::to_string(r.train_files) +
       " files, " + std::to_string(r.train_frames) + " frames" +
       (r.train_files_failed ? ", " + std::to_string(r.train_files_failed) + " failed" : std::string()) + ")\n";
  s += std::string(bullet) + "held-out subjects: " + join(r.test_subjects, " ") + " (" + std::to_string(r.test_files) +
       " files, " + std::to_string(r.test_frames) + " frames" +
       (r.test_files_failed ? ", " + std::to_string(r.test_files_failed) + " failed" : std::string()) + ")\n";
  s += std::string(bullet) + "random postures: " + std::to_string(r.random_postures) + ", seed " + std::to_string(r.seed) +
       ", every non-root rotation channel uniform in [-180, 180), root fixed, skeleton of " + r.random_skeleton + "\n";
  s += std::string(bullet) + "regions: " + fixed(r.bin_deg, 3) + "-deg cells, Gaussian smoothing " + fixed(r.smoothing_deg, 3) +
       " deg, " + fixed(100.0 * r.mass, 2) + "% of the smoothed mass kept\n";
  return s;
}

}  // namespace

std::string validation_markdown(const ValidationReport& r) {
  std::string s = "# Feasible regions: validation\n\n" + summary(r, "- ") + "\n";
  const auto h = header();
  s += "| " + join(h, " | ") + " |\n|";
  for (size_t k = 0; k < h.size(); ++k) s += k == 0 ? "---|" : "---:|";
  s += "\n";
  for (const auto& row : rows(r)) s += "| " + join(row.cells, " | ") + " |\n";
  s += "\nHeld-out inside: joint-frames of the held-out motions inside the joint's region (frames whose angles are "
       "undefined are left out). Random inside: the same for uniform random Euler postures. Shares of the square "
       "(plot area) and of the sphere (solid angle) of each region. Correlations (Pearson, over cells): the left "
       "joint's training histogram against its right twin's mirrored in omega (omega -> 360 - omega) and unmirrored, "
       "on raw counts and on the smoothed histograms the regions are cut from.\n";
  return s;
}

std::string validation_text(const ValidationReport& r) {
  std::string s = summary(r, "") + "\n";
  const auto h = header();
  std::vector<Row> all = rows(r);
  std::vector<size_t> width(h.size());
  for (size_t k = 0; k < h.size(); ++k) width[k] = h[k].size();
  for (const auto& row : all)
    for (size_t k = 0; k < h.size(); ++k) width[k] = std::max(width[k], row.cells[k].size());
  auto line = [&](const std::vector<std::string>& cells) {
    std::string l;
    for (size_t k = 0; k < cells.size(); ++k) {
      const std::string pad(width[k] - cells[k].size(), ' ');
      l += (k == 0 ? cells[k] + pad : "  " + pad + cells[k]);
    }
    while (!l.empty() && l.back() == ' ') l.pop_back();
    return l + "\n";
  };
  s += line(h);
  for (const auto& row : all) s += line(row.cells);
  return s;
}

std::string validation_json(const ValidationReport& r) {
  nlohmann::json j;
  j["train"] = {{"subjects", r.train_subjects}, {"files", r.train_files}, {"files_failed", r.train_files_failed}, {"frames", r.train_frames}};
  j["test"] = {{"subjects", r.test_subjects}, {"files", r.test_files}, {"files_failed", r.test_files_failed}, {"frames", r.test_frames}};
  j["random"] = {{"postures", r.random_postures}, {"seed", r.seed}, {"skeleton", r.random_skeleton}};
  j["regions"] = {{"bin_deg", r.bin_deg}, {"mass", r.mass}, {"smoothing_deg", r.smoothing_deg}};
  auto& joints = j["joints"] = nlohmann::json::array();
  for (const auto& jv : r.joints) {
    nlohmann::json o;
    o["joint"] = jv.joint;
    o["test_frames"] = jv.test_frames;
    o["test_inside"] = jv.test_inside;
    o["test_undefined"] = jv.test_undefined;
    o["test_inside_share"] = jv.test_inside_share();
    o["random_frames"] = jv.random_frames;
    o["random_inside"] = jv.random_inside;
    o["random_inside_share"] = jv.random_inside_share();
    o["share_of_square"] = jv.share_of_square;
    o["share_of_sphere"] = jv.share_of_sphere;
    if (!jv.twin.empty()) {
      o["twin"] = jv.twin;
      o["correlation_mirrored"] = jv.correlation_mirrored;
      o["correlation_unmirrored"] = jv.correlation_unmirrored;
      o["smoothed_correlation_mirrored"] = jv.smoothed_correlation_mirrored;
      o["smoothed_correlation_unmirrored"] = jv.smoothed_correlation_unmirrored;
    }
    joints.push_back(std::move(o));
  }
  j["overall"] = {{"test_joint_frames", r.test_joint_frames},
                  {"test_joint_inside_share", share(r.test_joint_inside, r.test_joint_frames)},
                  {"random_joint_frames", r.random_joint_frames},
                  {"random_joint_inside_share", share(r.random_joint_inside, r.random_joint_frames)},
                  {"test_body_frames", r.test_body_frames},
                  {"test_body_inside_share", share(r.test_body_inside, r.test_body_frames)},
                  {"random_body_frames", r.random_body_frames},
                  {"random_body_inside_share", share(r.random_body_inside, r.random_body_frames)}};
  return dump_utf8(j, 2) + "\n";
}

}  // namespace vtmotion
