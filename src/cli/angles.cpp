// vtmotion angles FILE [-o OUT.csv] [--frames A:B] [--profile P] [--table T] [--canonical] [--calibrated]:
// per-frame vector angle zeta and torsion angle omega of every analysed joint, as CSV.

#include <iostream>

#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/humanoid_test.hpp"
#include "vtmotion/rest_calibration.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion::cli {
namespace {

struct Options {
  std::vector<std::string> inputs;
  std::string output, frames, profile, table = "rule";
  bool canonical = false;
  bool calibrated = false;
};

int run_angles(const Options& o) {
  refuse_output_over_inputs(o.output, o.inputs);
  const MotionFile m = load_motion(o.inputs);
  const Skeleton& sk = m.skeleton;
  RigProfile storage;
  const RigProfile* profile = resolve_profile(o.profile, storage);
  // The rule works on any skeleton; the canonical tables need a humanoid.
  std::string refusal;
  const HumanoidMapping mapping =
      o.table == "rule" ? map_humanoid_if_tested(m, profile, refusal) : map_tested_humanoid(m, profile);
  if (!refusal.empty()) std::cerr << "warning: " << refusal << " (joints get no canonical names)\n";
  const std::vector<ReferenceJoints> refs = reference_table(sk, mapping, o.table);
  FrameRange range;
  if (!o.frames.empty()) range = frame_range_argument(o.frames, true);
  MotionAngles a = motion_angles(sk, m.motion, refs, range, 2);
  if (o.calibrated) {
    // The calibration the shipped model of this table uses.
    const RestCalibration c = rest_calibration(sk, mapping, refs, &m.motion,
                                               o.table == "paper" ? kRestCalibrationName : kRestBoneCalibrationName);
    if (!c.standing) throw Error("--calibrated: " + c.reason);
    apply_rest_calibration(c, a);
  }
  const std::vector<std::string> labels = o.canonical ? joint_labels(sk, &mapping) : std::vector<std::string>{};
  std::string csv = "frame,joint,zeta,omega\n";
  csv.reserve(csv.size() + static_cast<size_t>(a.frames) * refs.size() * 40);
  Progress progress("angles", a.frames);
  for (int f = 0; f < a.frames; ++f) {
    const std::string frame = std::to_string(a.first_frame + f * a.step);
    for (size_t k = 0; k < refs.size(); ++k) {
      csv += frame;
      csv += ',';
      append_csv_field(csv, o.canonical ? labels[refs[k].joint] : sk.joint(refs[k].joint).name);
      for (double v : {a.zeta(f, static_cast<int>(k)), a.omega(f, static_cast<int>(k))}) {
        csv += ',';
        if (std::isfinite(v)) append_number(csv, v);  // undefined angles are empty fields
      }
      csv += '\n';
    }
    progress.update(f + 1);
  }
  write_output(o.output, csv);
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "Write the vector angle zeta (degrees, [0, 180]) and the torsion angle omega (degrees, [0, 360), IUPAC sign) "
      "of every analysed joint per frame as CSV: frame,joint,zeta,omega (frames numbered from 0). An angle that is "
      "undefined in a frame (references collinear, bone on the axis, zero-length bone) is an empty field. The "
      "reference joints are those of `vtmotion refs` with the same --profile and --table.");
  auto o = std::make_shared<Options>();
  add_motion_argument(app, "FILE", o->inputs);
  app.add_option("-o,--output", o->output, "output CSV (default: standard output)");
  app.add_option("--frames", o->frames, "frame range A:B or A:B:STEP (0-based, half-open)");
  app.add_option("--profile", o->profile, "rig profile: built-in name or JSON file (default: detected)");
  add_table_option(app, o->table, "reference table: rule (default), canonical, paper or analysed (see `vtmotion refs --help`)");
  app.add_flag("--canonical", o->canonical, "name joints by their canonical humanoid names where mapped");
  app.add_flag("--calibrated", o->calibrated,
               "the angles as models learned with rest calibration see them (trunk frames mapped onto the canonical "
               "CMU rig; see README \"Checking other rigs\"), not the paper's raw angles");
  run = [=] { return run_angles(*o); };
}
Register reg("angles", setup);

}  // namespace
}  // namespace vtmotion::cli
