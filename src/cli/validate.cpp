// vtmotion validate: learn regions on some CMU subjects, measure them on held-out subjects and on
// random postures, and report region sizes and left/right symmetry.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "vtmotion/text.hpp"
#include "vtmotion/validate.hpp"

namespace vtmotion::cli {
namespace {

struct Args {
  std::vector<std::string> data;
  bool loso = false;
  bool no_tolerance = false;
  std::vector<std::string> extra;
  ToleranceFitOptions tolerance;
  std::vector<std::string> train_subjects{"02", "05", "06", "07", "08", "49"};
  std::vector<std::string> test_subjects{"10", "16", "26", "27", "29", "32"};
  int random = 10000;
  std::uint64_t seed = 1;
  std::string output;
  bool json = false;
  int threads = 0;
  double bin_deg = 2.0, mass = 0.995, smoothing_deg = 2.0;
  std::string table = "conditioned";
};

int run_loso(const Args& a) {
  CrossValidationOptions o;
  o.bin_deg = a.bin_deg;
  o.region.mass = a.mass;
  o.region.smoothing_deg = a.smoothing_deg;
  o.region.tolerance = !a.no_tolerance;
  o.tolerance = a.tolerance;
  o.threads = a.threads;
  o.random_postures = a.random;
  o.seed = a.seed;
  o.table = *parse_reference_table(a.table);
  o.extra = collect_motion_inputs(a.extra.empty() ? std::vector<std::string>{} : a.extra);
  const CrossValidationReport report = cross_validate_subjects(collect_motion_inputs(a.data), o);
  const std::string md = cross_validation_markdown(report);
  if (!a.output.empty()) write_output(a.output, md);
  std::cout << (a.json ? cross_validation_json(report) : md);
  return 0;
}

int run_validate(const Args& a) {
  if (a.data.empty()) throw Error("give the motion folder with --data DIR (for example shared/data/cmu-mb)");
  try {  // validate learns the paper's joints: their model must fit the size limit (fail before any work)
    check_model_size(a.bin_deg, paper_joint_order().size());
  } catch (const Error& e) {
    throw UsageError("--bin " + fmt::format("{:g}", a.bin_deg) + ": " + e.what());
  }
  if (a.loso) return run_loso(a);
  for (const auto& s : a.test_subjects)
    if (std::find(a.train_subjects.begin(), a.train_subjects.end(), s) != a.train_subjects.end())
      throw Error("subject " + s + " is both a training and a held-out subject");
  const std::vector<MotionInput> all = collect_motion_inputs(a.data);
  if (!a.output.empty()) {
    std::vector<std::string> read = a.data;
    for (const auto& in : all) read.push_back(in.motion.string());
    refuse_output_over_inputs(a.output, read);
  }
  const std::vector<MotionInput> test = select_subjects(all, a.test_subjects);
  std::vector<MotionInput> train;
  if (a.train_subjects.empty()) {  // every subject not held out
    for (const auto& in : all)
      if (std::find(a.test_subjects.begin(), a.test_subjects.end(), cmu_subject(in.motion)) == a.test_subjects.end())
        train.push_back(in);
  } else {
    train = select_subjects(all, a.train_subjects);
  }
  if (train.empty()) throw Error("no training motion of subjects " + (a.train_subjects.empty() ? std::string("(all)") : a.train_subjects[0] + "...") + " in " + a.data[0]);
  if (test.empty()) throw Error("no held-out motion of the test subjects in " + a.data[0]);
  ValidationOptions o;
  o.random_postures = a.random;
  o.seed = a.seed;
  o.bin_deg = a.bin_deg;
  o.region.mass = a.mass;
  o.region.smoothing_deg = a.smoothing_deg;
  o.threads = a.threads;
  o.table = *parse_reference_table(a.table);
  const ValidationReport report = validate_regions(train, test, o);
  // Subjects and file names are bytes: written as UTF-8 (text.hpp).
  if (!a.output.empty()) write_output(a.output, utf8_from_bytes(validation_markdown(report)));
  std::cout << (a.json ? validation_json(report) : utf8_from_bytes(validation_text(report)));
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "Learn feasible regions on some CMU subjects and measure them: the share of held-out joint-frames inside "
      "(per joint, overall, whole body), the share of uniform random Euler postures inside, each region's share "
      "of the (zeta, omega) square and of the sphere, and left/right symmetry (correlation of each left joint's "
      "histogram with its right twin's mirrored in omega against unmirrored). Subjects are the file-name prefix "
      "before '_' (02_01.bvh is subject 02).");
  auto a = std::make_shared<Args>();
  app.add_option("--data", a->data, "folders (or files, or @LIST) of motions, e.g. shared/data/cmu-mb")->required()->expected(1, -1);
  app.add_flag("--leave-one-subject-out", a->loso,
               "for every subject of the data learn on all the others (tolerances fitted on them) and check that subject: "
               "per subject, per joint, walks and all motions; ignores --train-subjects and --test-subjects");
  app.add_flag("--no-tolerance", a->no_tolerance, "with --leave-one-subject-out: the regions' cores alone (no tolerance)");
  app.add_option("--tolerance-share", a->tolerance.share,
                 "with --leave-one-subject-out: share of a held-out person's joint-frames the tolerance must hold")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 1.0));
  app.add_option("--tolerance-people", a->tolerance.subject_share,
                 "with --leave-one-subject-out: share of the held-out people that must reach it")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 1.0));
  app.add_option("--extra", a->extra, "with --leave-one-subject-out: also check these motions against the model of all subjects")
      ->expected(1, -1);
  app.add_option("--train-subjects", a->train_subjects, "subjects learned from, comma-separated; empty (\"\") = all not held out")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--test-subjects", a->test_subjects, "held-out subjects, comma-separated")->delimiter(',')->capture_default_str();
  app.add_option("--random", a->random, "number of random postures (0 = none)")->capture_default_str()->check(non_negative());
  app.add_option("--seed", a->seed, "seed of the random postures")->capture_default_str();
  app.add_option("-o,--output", a->output, "write the table as Markdown to this file");
  app.add_flag("--json", a->json, "print JSON instead of the table");
  app.add_option("--table", a->table, "reference frames learned and checked: conditioned (default) or paper (Table I)")
      ->check(CLI::IsMember({"conditioned", "paper"}))
      ->capture_default_str();
  app.add_option("--threads", a->threads, "learning threads (0 = all cores)")->capture_default_str();
  app.add_option("--bin", a->bin_deg, "histogram cell size in degrees")->capture_default_str();
  app.add_option("--mass", a->mass, "share of the smoothed mass kept in a region")->capture_default_str()->check(number_in(1e-9, 1.0));
  app.add_option("--smoothing", a->smoothing_deg, "Gaussian smoothing on the sphere, degrees")->capture_default_str()->check(number_in(0.0, 45.0));
  run = [a] {
    // An explicit empty list ("") means all subjects not held out.
    a->train_subjects.erase(std::remove(a->train_subjects.begin(), a->train_subjects.end(), ""), a->train_subjects.end());
    return run_validate(*a);
  };
}
Register reg("validate", setup);

}  // namespace
}  // namespace vtmotion::cli
