// Learning region models from motion files.
#include "vtmotion/learn.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <ctime>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "vtmotion/asf_amc.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/humanoid_test.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/rest_calibration.hpp"
#include "regions/angle_pass.hpp"

namespace vtmotion {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const fs::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// The .asf for an .amc: <dir>/<subject>.asf where subject is the stem before the first '_', else
// `fallback` (an .asf given explicitly), else the folder's only .asf unless the subject is a number.
fs::path skeleton_for_amc(const fs::path& amc, const fs::path& fallback) {
  const std::string stem = amc.stem().string();
  const std::string subject = stem.substr(0, stem.find('_'));
  const fs::path dir = amc.parent_path();
  std::error_code ec;
  for (const char* ext : {".asf", ".ASF"}) {
    const fs::path p = dir / (subject + ext);
    if (fs::is_regular_file(p, ec)) return p;
  }
  if (!fallback.empty()) return fallback;
  // A CMU-style subject number whose .asf is missing must not pair with another subject's skeleton.
  if (!subject.empty() && std::all_of(subject.begin(), subject.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return {};
  fs::path only;
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir.empty() ? fs::path(".") : dir, ec)) {
    if (e.is_regular_file(ec) && lower_extension(e.path()) == ".asf") {
      only = e.path();
      ++n;
    }
  }
  return n == 1 ? only : fs::path();
}

struct Collector {
  std::vector<MotionInput> out;
  std::set<std::string> seen;
  fs::path explicit_asf;

  void add_file(const fs::path& p) {
    const std::string ext = lower_extension(p);
    if (ext == ".asf") return;  // skeletons are found through their .amc files
    std::error_code ec;
    const std::string key = fs::weakly_canonical(fs::absolute(p, ec), ec).string();
    if (!seen.insert(key.empty() ? p.string() : key).second) return;
    MotionInput in;
    in.motion = p;
    if (ext == ".amc") in.skeleton = skeleton_for_amc(p, explicit_asf);
    out.push_back(std::move(in));
  }

  void add_directory(const fs::path& dir) {
    std::error_code ec;
    std::vector<fs::path> files;
    for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (!it->is_regular_file(ec)) continue;
      const std::string ext = lower_extension(it->path());
      if (ext == ".bvh" || ext == ".amc") files.push_back(it->path());
    }
    if (ec) throw Error("cannot read folder " + dir.string() + ": " + ec.message());
    std::sort(files.begin(), files.end());
    const fs::path saved = explicit_asf;
    explicit_asf.clear();  // in folders only subject .asf files (or a folder's only .asf) pair
    for (const auto& f : files) add_file(f);
    explicit_asf = saved;
  }

  void add_argument(const std::string& arg, bool allow_list) {
    if (allow_list && !arg.empty() && arg[0] == '@') {
      const fs::path list = arg.substr(1);
      const std::string text = [&] {
        try {
          return read_text_file(list);
        } catch (const std::exception& e) {
          throw Error("cannot read list " + list.string() + ": " + e.what());
        }
      }();
      std::istringstream lines(text);
      std::string line;
      while (std::getline(lines, line)) {
        while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
        std::size_t start = 0;
        while (start < line.size() && std::isspace(static_cast<unsigned char>(line[start]))) ++start;
        line = line.substr(start);
        if (line.empty() || line[0] == '#') continue;
        fs::path p = line;
        if (p.is_relative()) p = list.parent_path() / p;
        add_argument(p.string(), false);
      }
      return;
    }
    const fs::path p = arg;
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      add_directory(p);
    } else if (fs::exists(p, ec)) {
      if (lower_extension(p) == ".asf") explicit_asf = p;
      add_file(p);
    } else {
      throw Error("no such file or folder: " + arg);
    }
  }
};

}  // namespace

std::vector<MotionInput> collect_motion_inputs(const std::vector<std::string>& arguments) {
  Collector c;
  // Explicit .asf files first, so that "X.amc Y.asf" pairs like "Y.asf X.amc".
  for (const auto& a : arguments)
    if (lower_extension(a) == ".asf") c.add_argument(a, true);
  for (const auto& a : arguments)
    if (lower_extension(a) != ".asf") c.add_argument(a, true);
  std::sort(c.out.begin(), c.out.end(),
            [](const MotionInput& a, const MotionInput& b) { return a.motion.string() < b.motion.string(); });
  return std::move(c.out);
}

std::vector<MotionInput> shard_inputs(const std::vector<MotionInput>& inputs, int index, int count) {
  if (count < 1 || index < 1 || index > count)
    throw Error("shard must be K/N with 1 <= K <= N, got " + std::to_string(index) + "/" + std::to_string(count));
  std::vector<MotionInput> out;
  for (std::size_t i = 0; i < inputs.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(count)) == index - 1) out.push_back(inputs[i]);
  return out;
}

std::pair<int, int> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw Error("shard must be K/N (for example 2/8), got \"" + text + "\"");
    return std::stoi(s);
  };
  if (slash == std::string::npos) throw Error("shard must be K/N (for example 2/8), got \"" + text + "\"");
  const int k = number(text.substr(0, slash)), n = number(text.substr(slash + 1));
  if (n < 1 || k < 1 || k > n) throw Error("shard must be K/N with 1 <= K <= N, got \"" + text + "\"");
  return {k, n};
}

MotionFile load_motion_input(const MotionInput& input) {
  if (lower_extension(input.motion) == ".amc") {
    if (input.skeleton.empty())
      throw ParseError({input.motion.string(), 0, 0},
                       "no skeleton for this AMC file (expected " +
                           (input.motion.parent_path() / (input.motion.stem().string().substr(0, input.motion.stem().string().find('_')) + ".asf")).string() +
                           ")");
    return read_asf_amc(input.skeleton, input.motion);
  }
  return read_bvh(input.motion);
}

std::vector<ModelJoint> model_joints(const Skeleton& skeleton, const HumanoidMapping& mapping, bool all_joints,
                                     ReferenceTable table) {
  const std::vector<std::string> labels = joint_labels(skeleton, &mapping);
  std::vector<ModelJoint> out;
  std::vector<char> taken(skeleton.joint_count(), 0);
  auto push = [&](const ReferenceJoints& r) {
    if (r.joint < 0 || r.refs[0] < 0 || r.refs[1] < 0 || r.refs[2] < 0) return;
    if (taken[r.joint]) return;
    taken[r.joint] = 1;
    ModelJoint a;
    a.name = labels[r.joint];
    for (int k = 0; k < 3; ++k) a.ref_names[k] = labels[r.refs[k]];
    a.refs = r;
    out.push_back(std::move(a));
  };
  for (const ReferenceJoints& r :
       all_joints ? analysed_joints(skeleton, mapping, table) : canonical_reference_joints(skeleton, mapping, table))
    push(r);
  // The table's joints keep the table's reference names (alternatives "A|B" included), so a model names
  // the same references whichever alternative a rig resolved.
  for (ModelJoint& a : out)
    for (const auto& row : reference_table_rows(table))
      if (row.joint == a.name) {
        a.ref_names = row.refs;
        if (mapping.rig)
          for (const auto& o : mapping.rig->reference_overrides)
            if (o.joint == row.joint) a.ref_names = o.refs;
      }
  return out;
}

std::vector<ModelJoint> model_joints_of(const Skeleton& skeleton, const HumanoidMapping& mapping, const RegionModel& model,
                                        std::vector<MissingJoint>* missing) {
  const std::vector<std::string> labels = joint_labels(skeleton, &mapping);
  std::unordered_map<std::string, int> index;
  for (int j = 0; j < skeleton.joint_count(); ++j) index.emplace(labels[static_cast<std::size_t>(j)], j);
  const std::vector<bool> zero = zero_length_joints(skeleton);
  auto find = [&](std::string_view name) {  // the first alternative of "A|B" on this rig, by label
    return resolve_alternatives(name, [&](std::string_view n) {
      const auto it = index.find(std::string(n));
      return it == index.end() ? -1 : it->second;
    });
  };
  auto is_ancestor = [&](int a, int j) {
    for (int k = skeleton.parent(j); k >= 0; k = skeleton.parent(k))
      if (k == a) return true;
    return false;
  };
  std::vector<ModelJoint> out;
  for (const JointHistogram& h : model.joints) {
    ModelJoint a;
    a.name = h.joint;
    a.ref_names = h.refs;
    a.refs.joint = find(h.joint);
    for (int k = 0; k < 3; ++k) a.refs.refs[k] = find(h.refs[k]);
    const auto& r = a.refs.refs;
    const int v = a.refs.joint;
    std::string reason;
    if (v < 0) reason = "no joint maps to " + h.joint;
    else if (skeleton.parent(v) < 0) reason = "it is the root here";
    else if (zero[v]) reason = "it has zero length here";
    for (int k = 0; k < 3 && reason.empty(); ++k)
      if (r[k] < 0) reason = "its reference " + h.refs[k] + " is not on this rig";
    if (reason.empty() && (r[0] == r[1] || r[1] == r[2] || r[0] == r[2] || r[0] == v || r[1] == v || r[2] == v))
      reason = "its references coincide here";
    if (!reason.empty()) {
      if (missing) missing->push_back({h.joint, reason});
      continue;
    }
    a.refs.buildable = is_ancestor(r[0], v) && is_ancestor(r[1], v) && is_ancestor(r[2], v);
    out.push_back(std::move(a));
  }
  return out;
}

std::optional<ReferenceTable> model_reference_table(const RegionModel& model) {
  for (ReferenceTable t : {ReferenceTable::conditioned, ReferenceTable::paper}) {
    bool all = true, any = false;
    for (const auto& row : reference_table_rows(t))
      if (const JointHistogram* h = model.find(row.joint)) {
        any = true;
        all = all && h->refs == row.refs;
      }
    if (any && all) return t;
  }
  return std::nullopt;
}

std::uint64_t add_motion_to_model(RegionModel& model, const MotionFile& motion, const HumanoidMapping& mapping,
                                  bool all_joints, ReferenceTable table) {
  const Skeleton& sk = motion.skeleton;
  const std::vector<ModelJoint> joints = model_joints(sk, mapping, all_joints, table);
  if (joints.empty())
    throw Error("no humanoid joint could be analysed (profile " + (mapping.profile.empty() ? std::string("none") : mapping.profile) +
                " matched; see vtmotion refs --table canonical)");
  if (motion.motion.channel_count != sk.channel_count())
    throw Error("motion has " + std::to_string(motion.motion.channel_count) + " channels, skeleton " +
                std::to_string(sk.channel_count()));
  // Check every joint before changing the model, so a failing motion adds nothing.
  for (const auto& a : joints)
    if (const JointHistogram* h = model.find(a.name); h && (h->refs != a.ref_names || h->buildable != a.refs.buildable))
      throw Error("joint " + a.name + ": references " + a.ref_names[0] + ", " + a.ref_names[1] + ", " + a.ref_names[2] +
                  " here but " + h->refs[0] + ", " + h->refs[1] + ", " + h->refs[2] + " in the model");
  const std::optional<RestCalibration> calibration = detail::model_calibration_for(model, motion, mapping, joints);  // may throw
  std::vector<JointHistogram*> hist;
  for (const auto& a : joints) hist.push_back(&model.get_or_add(a.name, a.ref_names, a.refs.buildable));
  detail::AngleRunner run(sk, joints);
  if (calibration) run.calibration = &*calibration;
  for (int f = 0; f < motion.motion.frame_count; ++f) {
    run.frame(sk, motion.motion.frame(f).data());
    for (std::size_t k = 0; k < hist.size(); ++k) model.add(*hist[k], run.zeta[k], run.omega[k]);
  }
  return static_cast<std::uint64_t>(motion.motion.frame_count);
}

void sort_model_joints(RegionModel& model) {
  std::unordered_map<std::string, int> rank;
  int r = 0;
  for (const auto& n : paper_joint_order()) rank.emplace(n, r++);
  for (const auto& n : canonical_joint_names()) rank.emplace(n, r++);
  const int unknown = r;
  std::stable_sort(model.joints.begin(), model.joints.end(), [&](const JointHistogram& a, const JointHistogram& b) {
    const auto ia = rank.find(a.joint), ib = rank.find(b.joint);
    const int ra = ia == rank.end() ? unknown : ia->second, rb = ib == rank.end() ? unknown : ib->second;
    return ra != rb ? ra < rb : (ra == unknown && a.joint < b.joint);
  });
}

std::string utc_timestamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

LearnResult learn_regions(const std::vector<MotionInput>& inputs, const LearnOptions& options) {
  RegionModel empty(options.bin_deg);  // validates the bin size before any work
  // The paper's joints must fit the model's size limit before any work; more joints (--all-joints) are
  // checked as they are added, and stop the run at once (ModelSizeError).
  check_model_size(options.bin_deg, paper_joint_order().size());
  std::atomic<bool> too_large{false};
  std::string too_large_message;
  // Table I keeps the calibration its figures were measured with; the conditioned table's trunk frames
  // are well conditioned enough to align the rigs' rest trunk bones too (rest_calibration.hpp).
  if (options.rest_calibration)
    empty.calibration = std::string(options.table == ReferenceTable::paper ? kRestCalibrationName : kRestBoneCalibrationName);
  empty.reference_table = std::string(to_string(options.table));
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, std::min<int>(threads, static_cast<int>(std::max<std::size_t>(inputs.size(), 1))));
  // Per thread, one model per person (the tolerance fit needs each person's counts).
  std::vector<std::string> subject_of(inputs.size());
  std::vector<std::string> subjects;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    subject_of[i] = motion_subject(inputs[i].motion);
    subjects.push_back(subject_of[i]);
  }
  std::sort(subjects.begin(), subjects.end());
  subjects.erase(std::unique(subjects.begin(), subjects.end()), subjects.end());
  std::vector<std::map<std::string, RegionModel>> models(threads);
  std::vector<LearnFileReport> reports(inputs.size());
  std::atomic<std::size_t> next{0};
  std::mutex report_mutex;
  std::size_t done = 0;
  auto work = [&](int t) {
    for (std::size_t i = next++; i < inputs.size() && !too_large; i = next++) {
      RegionModel& model = models[t].try_emplace(subject_of[i], empty).first->second;
      LearnFileReport& rep = reports[i];
      rep.input = inputs[i].motion.string();
      try {
        const MotionFile m = load_motion_input(inputs[i]);
        const HumanoidMapping mapping = map_tested_humanoid(m, options.profile);
        rep.profile = mapping.profile;
        // add_motion_to_model checks everything before counting, so a failure leaves no partial counts.
        rep.frames = add_motion_to_model(model, m, mapping, options.all_joints, options.table);
        rep.ok = true;
      } catch (const ModelSizeError& e) {
        std::lock_guard<std::mutex> lock(report_mutex);
        if (!too_large.exchange(true)) too_large_message = e.what();
        return;
      } catch (const std::exception& e) {
        rep.ok = false;
        rep.error = e.what();
        rep.frames = 0;
      }
      std::lock_guard<std::mutex> lock(report_mutex);
      rep.done = ++done;
      rep.total = inputs.size();
      if (options.on_file) options.on_file(rep);
    }
  };
  if (threads == 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work, t);
    for (auto& th : pool) th.join();
  }
  if (too_large) throw ModelSizeError(too_large_message);
  LearnResult result;
  result.model = empty;
  for (const std::string& subject : subjects) {
    RegionModel person = empty;
    for (const auto& per_thread : models)
      if (auto it = per_thread.find(subject); it != per_thread.end()) person.merge(it->second);
    if (person.joints.empty()) continue;  // every file of this person failed
    sort_model_joints(person);
    result.model.merge(person);
    result.subjects.push_back(subject);
    result.subject_models.push_back(std::move(person));
  }
  std::set<std::string> profiles;
  auto& pv = result.model.provenance;
  pv = {};
  for (const auto& rep : reports) {
    if (rep.ok) {
      ++result.files_ok;
      result.frames += rep.frames;
      pv.inputs.push_back(rep.input);
      if (!rep.profile.empty()) profiles.insert(rep.profile);
    } else {
      ++result.files_failed;
      result.failures.push_back(rep);
    }
  }
  result.model.profile.clear();
  for (const auto& p : profiles) result.model.profile += (result.model.profile.empty() ? "" : ",") + p;
  pv.frames = result.frames;
  pv.files = result.files_ok;
  pv.files_failed = result.files_failed;
  pv.date = utc_timestamp();
  pv.tool_version = VTMOTION_VERSION;
  sort_model_joints(result.model);
  if (options.fit_tolerance)
    result.tolerances = fit_model_tolerances(result.model, result.subject_models, result.subjects, options.region,
                                             options.tolerance);
  return result;
}

std::string motion_subject(const std::filesystem::path& motion) {
  const std::string stem = motion.stem().string();
  const auto p = stem.find('_');
  return p == std::string::npos || p == 0 ? stem : stem.substr(0, p);
}

}  // namespace vtmotion
