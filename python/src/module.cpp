// vtmotion's Python module (pybind11): the library's readers, writers, kinematics, vector-torsion
// angles, check, retarget, sample and score, with numpy arrays. The library is used as it is; this
// file only converts (python/vtmotion/__init__.pyi documents the calls). Long work runs without the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "vtmotion/asf_amc.hpp"
#include "vtmotion/body_scale.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/gltf_writer.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/metrics.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/region_penalty.hpp"
#include "vtmotion/retarget.hpp"
#include "vtmotion/sampling.hpp"
#include "vtmotion/text.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace py = pybind11;
using namespace vtmotion;

namespace {

using Array = py::array_t<double, py::array::c_style>;

// A numpy array over `data` (moved to the heap, owned by the array: no copy).
template <typename T>
py::array_t<T> own(std::vector<T>&& data, std::vector<py::ssize_t> shape) {
  auto* held = new std::vector<T>(std::move(data));
  py::capsule free(held, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, held->data(), free);
}

// A FrameRange from None, an int pair or triple, or "A:B[:S]".
FrameRange frame_range(const py::object& frames) {
  if (frames.is_none()) return {};
  if (py::isinstance<py::str>(frames)) return parse_frame_range(frames.cast<std::string>().c_str(), true);
  const auto v = frames.cast<std::vector<int>>();
  if (v.size() < 2 || v.size() > 3) throw Error("frames: give (begin, end) or (begin, end, step), or 'A:B[:S]'");
  return {v[0], v[1], v.size() == 3 ? v[2] : 1};
}

int thread_count(int threads) {
  return threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// The folder of the installed package's models (python/vtmotion/data, set by __init__.py), used when no
// model is given and $VTMOTION_MODEL is not set; else the library's own search (read_default_model).
std::filesystem::path& packaged_models() {
  static std::filesystem::path path;
  return path;
}

// The model at `path`, or the shipped model of `table` ("conditioned", the default, or "paper").
RegionModel load_model(const std::optional<std::filesystem::path>& path, const std::string& table = "conditioned") {
  const auto t = parse_reference_table(table);
  if (!t) throw Error("table must be 'conditioned' or 'paper', not '" + table + "'");
  if (path) return read_region_model(*path);
  const char* env = std::getenv("VTMOTION_MODEL");
  const std::filesystem::path packaged =
      packaged_models() / (*t == ReferenceTable::paper ? "paper-model.json" : "default-model.json");
  if ((!env || !*env) && !packaged_models().empty() && std::filesystem::is_regular_file(packaged))
    return read_region_model(packaged);
  return read_default_model(*t);
}

// A profile name (built-in) or a profile JSON file, into storage; nullptr for None.
const RigProfile* profile_of(const std::optional<std::string>& name, RigProfile& storage) {
  if (!name) return nullptr;
  if (const RigProfile* p = find_builtin_profile(*name)) return p;
  storage = read_profile(*name);
  return &storage;
}

py::object json_to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

// --- Motion -------------------------------------------------------------------------------------

std::vector<std::string> joint_names(const Skeleton& sk) {
  std::vector<std::string> out;
  for (const Joint& j : sk.joints()) out.push_back(utf8_from_bytes(j.name));
  return out;
}

std::vector<std::string> channel_names(const Skeleton& sk) {
  std::vector<std::string> out(static_cast<std::size_t>(sk.channel_count()));
  for (const Joint& j : sk.joints())
    for (std::size_t k = 0; k < j.channels.size(); ++k)
      out[j.first_channel + k] = utf8_from_bytes(j.name) + "." + std::string(to_string(j.channels[k]));
  return out;
}

py::array_t<int> parents(const Skeleton& sk) {
  std::vector<int> p = sk.parents();
  const auto n = static_cast<py::ssize_t>(p.size());
  return own(std::move(p), {n});
}

Array offsets(const Skeleton& sk) {
  std::vector<double> v;
  for (const Joint& j : sk.joints()) v.insert(v.end(), {j.offset.x(), j.offset.y(), j.offset.z()});
  return own(std::move(v), {sk.joint_count(), 3});
}

// The channels as a writable (frames, channels) view of the motion's own values (no copy; the array
// keeps the Motion alive).
py::array channels_view(py::object self) {
  MotionFile& m = self.cast<MotionFile&>();
  return py::array_t<double>({static_cast<py::ssize_t>(m.motion.frame_count), static_cast<py::ssize_t>(m.motion.channel_count)},
                             m.motion.values.data(), self);
}

void set_channels(MotionFile& m, const Array& values) {
  if (values.ndim() != 2 || values.shape(1) != m.skeleton.channel_count())
    throw Error("channels: need a (frames, " + std::to_string(m.skeleton.channel_count()) + ") array");
  const auto frames = static_cast<int>(values.shape(0));
  std::vector<double> v(values.data(), values.data() + values.size());
  for (double x : v)
    if (!std::isfinite(x)) throw Error("channels: a value is not finite");
  m.motion.values = std::move(v);
  m.motion.frame_count = frames;
  m.motion.channel_count = m.skeleton.channel_count();
}

Array positions(const MotionFile& m, const py::object& frames, int threads) {
  const FrameRange r = resolve(frame_range(frames), m.motion.frame_count);
  std::vector<Eigen::Vector3d> p;
  {
    py::gil_scoped_release nogil;
    p = world_positions(m.skeleton, m.motion, r, thread_count(threads));
  }
  // The library's frames x joints vector of 3-vectors is the array's memory (no copy).
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));
  const auto count = static_cast<py::ssize_t>(p.size() / std::max(1, m.skeleton.joint_count()));
  auto* held = new std::vector<Eigen::Vector3d>(std::move(p));
  py::capsule free(held, [](void* q) { delete static_cast<std::vector<Eigen::Vector3d>*>(q); });
  return Array({count, static_cast<py::ssize_t>(m.skeleton.joint_count()), py::ssize_t{3}},
               reinterpret_cast<const double*>(held->data()), free);
}

// Local rotations per frame and joint: quaternions (x, y, z, w) or 3x3 matrices.
Array local_rotations(const MotionFile& m, const py::object& frames, const std::string& kind) {
  if (kind != "quaternion" && kind != "matrix") throw Error("kind must be 'quaternion' or 'matrix', not '" + kind + "'");
  const FrameRange r = resolve(frame_range(frames), m.motion.frame_count);
  const int n = m.skeleton.joint_count();
  const int per = kind == "matrix" ? 9 : 4;
  std::vector<double> out;
  int count = 0;
  {
    py::gil_scoped_release nogil;
    for (int f = r.begin; f < r.end; f += r.step, ++count)
      for (int j = 0; j < n; ++j) {
        const Eigen::Matrix3d rot = local_rotation(m.skeleton.layout(j), m.motion.frame(f).data());
        if (per == 9) {
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) out.push_back(rot(a, b));
        } else {
          const Eigen::Quaterniond q(rot);
          out.insert(out.end(), {q.x(), q.y(), q.z(), q.w()});
        }
      }
  }
  if (per == 9) return own(std::move(out), {count, n, 3, 3});
  return own(std::move(out), {count, n, 4});
}

BvhWriteOptions bvh_options(const std::optional<std::string>& order, const py::object& frames, bool sanitize,
                            bool keep_position_channels) {
  BvhWriteOptions o;
  o.keep_position_channels = keep_position_channels;
  if (order) {
    o.order = parse_euler_order(*order);
    if (!o.order) throw Error("order must be one of XYZ XZY YXZ YZX ZXY ZYX, not '" + *order + "'");
  }
  o.frames = frame_range(frames);
  o.sanitize_names = sanitize;
  return o;
}

void write_file(const MotionFile& m, const std::filesystem::path& path, const std::optional<std::string>& order,
                const py::object& frames, bool sanitize, bool keep_position_channels) {
  const BvhWriteOptions o = bvh_options(order, frames, sanitize, keep_position_channels);
  py::gil_scoped_release nogil;
  write_text_file_atomic(path, write_motion_for(path.string(), m.skeleton, m.motion, o));
}

MotionFile make_motion(Skeleton skeleton, Motion motion, std::string source) {
  MotionFile m;
  m.skeleton = std::move(skeleton);
  m.motion = std::move(motion);
  m.source = std::move(source);
  return m;
}

// --- readers ------------------------------------------------------------------------------------

BvhReadOptions read_options(const std::string& root_offset) {
  BvhReadOptions o;
  const auto r = parse_root_offset(root_offset);
  if (!r) throw Error("root_offset must be 'replace', 'add' or 'auto', not '" + root_offset + "'");
  o.root_offset = *r;
  return o;
}

// --- vector-torsion angles ----------------------------------------------------------------------

std::vector<ReferenceJoints> table_of(const Skeleton& sk, const HumanoidMapping& mapping, const std::string& table) {
  // The same choice as the CLI's --table (src/cli/common.cpp reference_table).
  if (table == "canonical") return canonical_reference_joints(sk, mapping, ReferenceTable::conditioned);
  if (table == "paper") return canonical_reference_joints(sk, mapping, ReferenceTable::paper);
  if (table == "analysed") return analysed_joints(sk, mapping, ReferenceTable::conditioned);
  if (table != "rule") throw Error("table must be 'rule', 'canonical', 'paper' or 'analysed', not '" + table + "'");
  std::vector<ReferenceJoints> refs = reference_joints(sk, &mapping);
  sort_paper_first(refs, mapping);
  return refs;
}

py::dict angles(const MotionFile& m, const std::string& table, const py::object& frames,
                const std::optional<std::string>& profile, int threads) {
  RigProfile storage;
  const HumanoidMapping mapping = map_humanoid(m.skeleton, profile_of(profile, storage));
  std::vector<ReferenceJoints> refs = table_of(m.skeleton, mapping, table);
  const FrameRange r = frame_range(frames);
  MotionAngles a;
  {
    py::gil_scoped_release nogil;
    a = motion_angles(m.skeleton, m.motion, refs, r, thread_count(threads));
  }
  py::list joints, references;
  for (const auto& ref : a.refs) {
    joints.append(utf8_from_bytes(m.skeleton.joint(ref.joint).name));
    py::list three;
    for (int k : ref.refs) three.append(k >= 0 ? py::object(py::str(utf8_from_bytes(m.skeleton.joint(k).name))) : py::none());
    references.append(three);
  }
  const auto rows = static_cast<py::ssize_t>(a.frames), cols = static_cast<py::ssize_t>(a.refs.size());
  py::dict out;
  out["joints"] = joints;
  out["references"] = references;
  out["first_frame"] = a.first_frame;
  out["step"] = a.step;
  out["zeta"] = own(std::move(a.zeta_deg), {rows, cols});
  out["omega"] = own(std::move(a.omega_deg), {rows, cols});
  out["profile"] = mapping.profile;
  return out;
}

// --- check --------------------------------------------------------------------------------------

py::dict check(const MotionFile& m, const std::optional<std::filesystem::path>& model_path, int worst,
               const std::optional<std::string>& profile, double mass, double smoothing, bool trajectories,
               const std::string& table) {
  RigProfile storage;
  CheckOptions o;
  o.worst = worst;
  o.region.mass = mass;
  o.region.smoothing_deg = smoothing;
  o.profile = profile_of(profile, storage);
  o.keep_trajectories = trajectories;
  CheckResult r;
  {
    py::gil_scoped_release nogil;
    const RegionModel model = load_model(model_path, table);
    r = check_motion(m, model, o);
  }
  py::list joints;
  for (auto& jc : r.joints) {
    py::dict d;
    d["joint"] = jc.joint;
    d["rig_joint"] = utf8_from_bytes(jc.rig_joint);
    d["frames"] = jc.frames;
    d["outside_frames"] = jc.outside_frames;
    d["undefined_frames"] = jc.undefined_frames;
    d["zeta_only_frames"] = jc.zeta_only_frames;
    d["outside_share"] = jc.outside_share;
    d["max_distance_deg"] = jc.max_distance_deg;
    py::list w;
    for (const auto& f : jc.worst) {
      py::dict wf;
      wf["frame"] = f.frame;
      wf["zeta"] = f.zeta_deg;
      wf["omega"] = f.omega_deg;
      wf["distance_deg"] = f.distance_deg;
      w.append(wf);
    }
    d["worst"] = w;
    if (trajectories) {
      std::vector<double> t;
      for (const auto& z : jc.trajectory) t.insert(t.end(), {z[0], z[1]});
      const auto rows = static_cast<py::ssize_t>(jc.trajectory.size());
      d["trajectory"] = own(std::move(t), {rows, 2});
    }
    joints.append(d);
  }
  py::dict out;
  out["file"] = m.source;
  out["profile"] = r.profile;
  out["calibration"] = r.calibration;
  out["frames"] = r.frames;
  out["joints"] = joints;
  out["frames_outside"] = r.frames_outside;
  out["whole_body_outside_share"] = r.whole_body_outside_share;
  out["not_checked"] = r.not_checked;
  out["not_checked_reasons"] = r.not_checked_reasons;
  out["paper_joints_checked"] = r.paper_joints_checked;
  out["paper_joints_in_model"] = r.paper_joints_in_model;
  out["whole_body_partial"] = r.partial();
  return out;
}

// --- a joint's region -----------------------------------------------------------------------------

py::dict region(const std::string& joint, const std::optional<std::filesystem::path>& model_path, double mass,
                double smoothing, const std::string& table) {
  const RegionModel model = load_model(model_path, table);
  const JointHistogram* h = model.find(joint);
  if (!h) {
    std::string names;
    for (const auto& j : model.joints) names += (names.empty() ? "" : ", ") + j.joint;
    throw Error("the model has no joint '" + joint + "' (it has " + names + ")");
  }
  FeasibleRegionOptions o;
  o.mass = mass;
  o.smoothing_deg = smoothing;
  const FeasibleRegion r(*h, model, o);
  const py::ssize_t zb = model.zeta_bins(), wb = model.omega_bins();
  std::vector<double> counts(h->counts.begin(), h->counts.end());
  py::array_t<bool> inside({zb, wb});
  auto in = inside.mutable_unchecked<2>();
  for (py::ssize_t z = 0; z < zb; ++z)
    for (py::ssize_t w = 0; w < wb; ++w) in(z, w) = r.inside()[z * wb + w] != 0;
  py::dict out;
  out["joint"] = h->joint;
  out["references"] = std::vector<std::string>(h->refs.begin(), h->refs.end());
  out["bin_deg"] = model.bin_deg();
  out["counts"] = own(std::move(counts), {zb, wb});
  out["smoothed"] = own(std::vector<double>(r.smoothed()), {zb, wb});
  out["inside"] = inside;
  out["share_of_sphere"] = r.share_of_sphere();
  return out;
}

// --- retarget -----------------------------------------------------------------------------------

// The summary as the CLI's --summary writes its retarget part (src/cli/retarget.cpp summary_json, which
// lives in the CLI; the outside shares and the score there come from check() and score() runs).
nlohmann::json summary_json(const RetargetResult& r, FrameRange range) {
  const RetargetSummary& s = r.summary;
  nlohmann::json j;
  j["method"] = s.method;
  j["source_profile"] = s.source_profile;
  j["target_profile"] = s.target_profile;
  j["frames"] = s.frames;
  j["first_frame"] = range.begin;
  j["frame_step"] = range.step;
  j["frame_time"] = r.motion.frame_time;
  j["leg_ratio"] = s.leg_ratio;
  j["source_height"] = s.source_height;
  j["target_height"] = s.target_height;
  j["source_reference"] = s.source_reference;
  j["target_reference"] = s.target_reference;
  j["added_pose_frame"] = s.added_pose_frame;
  auto& mapped = j["mapped"] = nlohmann::json::array();
  for (const auto& [t, src] : s.mapped) mapped.push_back({{"target", utf8_from_bytes(t)}, {"source", utf8_from_bytes(src)}});
  std::vector<std::string> unmapped;
  for (const auto& u : s.target_unmapped) unmapped.push_back(utf8_from_bytes(u));
  j["target_unmapped"] = unmapped;
  std::vector<std::string> bridges;
  for (const auto& b : s.target_bridges) bridges.push_back(utf8_from_bytes(b));
  j["target_bridges"] = bridges;
  j["term_cost"] = s.term_cost;
  auto& c = j["contacts"] = nlohmann::json::array();
  for (const auto& fc : s.contacts)
    c.push_back({{"joint", fc.joint},
                 {"target_joint", utf8_from_bytes(fc.target_joint)},
                 {"frames", fc.frames},
                 {"share", fc.share},
                 {"runs", fc.runs},
                 {"intervals", fc.intervals}});
  j["solver_iterations"] = s.solver_iterations;
  j["terminations"] = s.terminations;
  j["unconverged_frames"] = s.unconverged_frames;
  j["feasibility_terms"] = s.feasibility_terms;
  j["seconds_solve"] = s.seconds_solve;
  j["seconds_total"] = s.seconds_total;
  j["frames_per_second"] = s.seconds_solve > 0 ? s.frames / s.seconds_solve : 0.0;
  j["ms_per_frame"] = s.frames ? 1000.0 * s.seconds_solve / s.frames : 0.0;
  return j;
}

py::tuple retarget_py(const MotionFile& source, const std::optional<MotionFile>& target, const std::optional<std::string>& scale,
                      const std::string& method, const py::object& frames, const std::optional<std::string>& weights,
                      const std::string& hands, bool contacts, const std::optional<std::filesystem::path>& model_path,
                      const std::optional<std::string>& map, const std::optional<std::string>& source_map) {
  if (target.has_value() == scale.has_value()) throw Error("give either target= (a Motion) or scale= (e.g. 'legs=1.2')");
  RigProfile src_storage, tgt_storage;
  RetargetOptions opt;
  opt.source_profile = profile_of(source_map, src_storage);
  opt.target_profile = profile_of(map, tgt_storage);
  const auto m = parse_retarget_method(method);
  if (!m) throw Error("method must be vt, ik or copy, not '" + method + "'");
  opt.method = *m;
  if (weights) parse_weights(*weights, opt.weights);
  if (!frames.is_none()) opt.frames = frame_range(frames);
  if (hands != "relative" && hands != "absolute") throw Error("hands must be 'relative' or 'absolute'");
  opt.hands_absolute = hands == "absolute";
  opt.contacts = contacts;
  RetargetResult r;
  FrameRange range;
  {
    py::gil_scoped_release nogil;
    std::optional<RegionModel> model;
    std::optional<RegionPenaltyModel> fields;
    if (opt.method == RetargetMethod::vt || model_path) model = load_model(model_path);
    if (opt.method == RetargetMethod::vt) fields.emplace(*model);
    opt.model = model ? &*model : nullptr;
    opt.fields = fields ? &*fields : nullptr;
    MotionFile tgt;
    if (target) {
      tgt = *target;
    } else {
      const HumanoidMapping ms = map_humanoid(source.skeleton, opt.source_profile);
      tgt.skeleton = scale_skeleton(source.skeleton, ms, parse_scale_spec(*scale));
      tgt.motion = source.motion;
      tgt.source = "scaled(" + *scale + ")";
      opt.target_profile = opt.source_profile;
    }
    r = retarget(source, tgt, opt);
    range = resolve(opt.frames, source.motion.frame_count);
  }
  nlohmann::json summary = summary_json(r, range);
  summary["source"] = source.source;
  MotionFile out = make_motion(std::move(r.skeleton), std::move(r.motion), "retarget(" + source.source + ")");
  return py::make_tuple(std::move(out), json_to_python(summary));
}

// --- sample -------------------------------------------------------------------------------------

py::tuple sample_py(const MotionFile& skeleton, int count, std::uint64_t seed, const std::string& method,
                    const std::optional<std::filesystem::path>& model_path, int threads, bool reject, bool feet_on_floor,
                    bool random_heading, int max_attempts, double density_power, const std::optional<std::string>& profile) {
  const auto m = parse_sample_method(method);
  if (!m) throw Error("method must be vt or uniform, not '" + method + "'");
  if (*m == SampleMethod::box) throw Error("method 'box' needs training data: use the command line (vtmotion sample --method box --train ...)");
  if (count < 0) throw Error("count must be >= 0");
  RigProfile storage;
  SampleOptions opt;
  opt.method = *m;
  opt.seed = seed;
  opt.density_power = density_power;
  opt.max_attempts = max_attempts;
  opt.feet_on_floor = feet_on_floor;
  opt.random_heading = random_heading;
  const bool redraw = reject && *m == SampleMethod::vt;
  opt.reject_outside = redraw;
  opt.reject_self_intersection = redraw;
  opt.profile = profile_of(profile, storage);
  SampleCounts counts;
  MotionFile out;
  {
    py::gil_scoped_release nogil;
    std::optional<RegionModel> model;
    if (*m == SampleMethod::vt) model = load_model(model_path);
    const PostureSampler sampler(skeleton, model ? &*model : nullptr, opt);
    Motion postures = sampler.sample_postures(count, counts, thread_count(threads));
    out = make_motion(sampler.skeleton(), std::move(postures), "sample(" + skeleton.source + ")");
  }
  py::dict c;
  c["postures"] = counts.postures;
  c["attempts"] = counts.attempts;
  c["accepted_at_first_attempt"] = counts.accepted_first;
  c["redrawn"] = counts.attempts - counts.postures;
  c["never_passed"] = counts.exhausted;
  c["redrawn_outside_by_joint"] = counts.outside;
  c["redrawn_self_intersection_by_pair"] = counts.self_intersection;
  c["degenerate"] = counts.degenerate;
  return py::make_tuple(std::move(out), c);
}

// --- score --------------------------------------------------------------------------------------

py::object score_py(const MotionFile& source, const MotionFile& output, const std::optional<MotionFile>& target,
                    const std::optional<std::filesystem::path>& model_path, bool use_model,
                    const std::optional<double>& time_offset) {
  std::string text;
  {
    py::gil_scoped_release nogil;
    ScoreOptions opt;
    if (time_offset) opt.time_offset = *time_offset;
    if (target) opt.target = &target->skeleton;
    std::optional<RegionModel> model;
    if (use_model) {
      model = load_model(model_path);
      opt.model = &*model;
      opt.model_name = model_path ? model_path->string() : "shipped";
    }
    const MeasuredMotion s = measure_motion(source, opt.source);
    const MeasuredMotion o = measure_motion(output, opt.output);
    text = score_json(score_motion(s, o, opt));
  }
  return py::module_::import("json").attr("loads")(text);
}

}  // namespace

PYBIND11_MODULE(_vtmotion, m) {
  m.doc() = "vtmotion: human motion capture (BVH, ASF/AMC), vector-torsion angles, feasible regions, retargeting, sampling";
  m.attr("__version__") = VTMOTION_VERSION;

  // Errors: ParseError (bad file content, with file, line, column) and Error (bad arguments or state).
  static py::exception<vtmotion::Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<vtmotion::ParseError> parse_error(m, "ParseError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const vtmotion::ParseError& e) {
      py::object instance = py::reinterpret_borrow<py::object>(parse_error.ptr())(e.what());
      instance.attr("file") = e.where().file;
      instance.attr("line") = e.where().line;
      instance.attr("column") = e.where().column;
      instance.attr("message") = e.message();
      PyErr_SetObject(parse_error.ptr(), instance.ptr());
    } catch (const vtmotion::Error& e) {
      error(e.what());
    }
  });

  py::class_<Skeleton>(m, "Skeleton")
      .def_property_readonly("joint_names", &joint_names)
      .def_property_readonly("channel_names", &channel_names)
      .def_property_readonly("parents", &parents)
      .def_property_readonly("offsets", &offsets)
      .def_property_readonly("joint_count", &Skeleton::joint_count)
      .def_property_readonly("channel_count", &Skeleton::channel_count)
      .def_property_readonly("rest_height", &Skeleton::rest_height)
      .def("find", [](const Skeleton& s, const std::string& name) { return s.find(name); }, py::arg("name"))
      .def("__repr__", [](const Skeleton& s) {
        return "<vtmotion.Skeleton " + std::to_string(s.joint_count()) + " joints, " + std::to_string(s.channel_count()) + " channels>";
      });

  py::class_<MotionFile>(m, "Motion")
      .def_property_readonly("skeleton", [](const MotionFile& f) { return f.skeleton; })
      .def_property("channels", &channels_view, &set_channels)
      .def_property("frame_time", [](const MotionFile& f) { return f.motion.frame_time; },
                    [](MotionFile& f, double t) {
                      if (!(t > 0) || !std::isfinite(t)) throw Error("frame_time must be positive");
                      f.motion.frame_time = t;
                    })
      .def_property_readonly("frame_count", [](const MotionFile& f) { return f.motion.frame_count; })
      .def_property_readonly("source", [](const MotionFile& f) { return f.source; })
      .def_property_readonly("root_offset", [](const MotionFile& f) { return std::string(to_string(f.root_offset)); })
      .def_property_readonly("warnings", [](const MotionFile& f) {
        std::vector<std::string> w;
        for (const auto& x : f.warnings) w.push_back(ParseError(x.where, x.message).what());
        return w;
      })
      .def("positions", &positions, py::arg("frames") = py::none(), py::arg("threads") = 0)
      .def("local_rotations", &local_rotations, py::arg("frames") = py::none(), py::arg("kind") = "quaternion")
      .def("write", &write_file, py::arg("path"), py::arg("order") = py::none(), py::arg("frames") = py::none(),
           py::arg("sanitize_names") = false, py::arg("keep_position_channels") = false)
      .def("bvh_text", [](const MotionFile& f, const std::optional<std::string>& order, const py::object& frames, bool sanitize,
                          bool keep) {
             const BvhWriteOptions o = bvh_options(order, frames, sanitize, keep);
             py::gil_scoped_release nogil;
             return write_bvh(f.skeleton, f.motion, o);
           }, py::arg("order") = py::none(), py::arg("frames") = py::none(), py::arg("sanitize_names") = false,
           py::arg("keep_position_channels") = false)
      .def("gltf_bytes", [](const MotionFile& f, const py::object& frames, bool binary) {
             GltfWriteOptions o;
             o.frames = frame_range(frames);
             o.binary = binary;
             std::string bytes;
             {
               py::gil_scoped_release nogil;
               bytes = write_gltf(f.skeleton, f.motion, o);
             }
             return py::bytes(bytes);
           }, py::arg("frames") = py::none(), py::arg("binary") = true)
      .def("copy", [](const MotionFile& f) { return f; })
      .def("__repr__", [](const MotionFile& f) {
        return "<vtmotion.Motion '" + f.source + "': " + std::to_string(f.skeleton.joint_count()) + " joints, " +
               std::to_string(f.motion.frame_count) + " frames>";
      });

  m.def("read_bvh", [](const std::filesystem::path& path, const std::string& root_offset) {
          const BvhReadOptions o = read_options(root_offset);
          py::gil_scoped_release nogil;
          return read_bvh(path, o);
        }, py::arg("path"), py::arg("root_offset") = "auto");
  m.def("parse_bvh", [](const std::string& text, const std::string& name, const std::string& root_offset) {
          const BvhReadOptions o = read_options(root_offset);
          py::gil_scoped_release nogil;
          return parse_bvh(text, name, o);
        }, py::arg("text"), py::arg("name") = "<string>", py::arg("root_offset") = "auto");
  m.def("read_asf_amc", [](const std::filesystem::path& asf, const std::filesystem::path& amc, double frame_time) {
          py::gil_scoped_release nogil;
          return read_asf_amc(asf, amc, frame_time);
        }, py::arg("asf"), py::arg("amc"), py::arg("frame_time") = 1.0 / 120.0);
  m.def("vector_torsion", &angles, py::arg("motion"), py::arg("table") = "rule", py::arg("frames") = py::none(),
        py::arg("profile") = py::none(), py::arg("threads") = 0);
  m.def("check", &check, py::arg("motion"), py::arg("model") = py::none(), py::arg("worst") = 5,
        py::arg("profile") = py::none(), py::arg("mass") = 0.995, py::arg("smoothing") = 2.0, py::arg("trajectories") = false,
        py::arg("table") = "conditioned");
  m.def("region", &region, py::arg("joint"), py::arg("model") = py::none(), py::arg("mass") = 0.995,
        py::arg("smoothing") = 2.0, py::arg("table") = "conditioned");
  m.def("_set_packaged_models", [](const std::filesystem::path& p) { packaged_models() = p; });
  m.def("retarget", &retarget_py, py::arg("source"), py::arg("target") = py::none(), py::arg("scale") = py::none(),
        py::arg("method") = "vt", py::arg("frames") = py::none(), py::arg("weights") = py::none(),
        py::arg("hands") = "relative", py::arg("contacts") = true, py::arg("model") = py::none(), py::arg("map") = py::none(),
        py::arg("source_map") = py::none());
  m.def("sample", &sample_py, py::arg("skeleton"), py::arg("count") = 100, py::arg("seed") = 1, py::arg("method") = "vt",
        py::arg("model") = py::none(), py::arg("threads") = 1, py::arg("reject") = true, py::arg("feet_on_floor") = true,
        py::arg("random_heading") = false, py::arg("max_attempts") = 1000, py::arg("density_power") = 1.0,
        py::arg("profile") = py::none());
  m.def("score", &score_py, py::arg("source"), py::arg("output"), py::arg("target") = py::none(), py::arg("model") = py::none(),
        py::arg("use_model") = true, py::arg("time_offset") = py::none());
}
