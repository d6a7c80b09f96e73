// The built-in benchmark suite: target bodies, source motions, the commercial trials, the subject split.
#include <algorithm>
#include <map>
#include <set>

#include "vtmotion/benchmark.hpp"

namespace vtmotion {

namespace fs = std::filesystem;

std::vector<BenchBody> builtin_bench_bodies(const fs::path& data) {
  std::vector<BenchBody> b;
  auto scaled = [&](std::string name, std::string spec) { b.push_back({std::move(name), std::move(spec), {}, false, false, ""}); };
  auto file = [&](std::string name, fs::path f) {
    if (fs::exists(f)) b.push_back({std::move(name), "", std::move(f), false, false, ""});
  };
  scaled("uniform 0.8", "all=0.8");
  scaled("uniform 1.25", "all=1.25");
  scaled("long legs", "thigh=1.35,shin=1.35");
  scaled("short arms", "arms=0.7");
  scaled("child", "head=1.3,legs=0.75,arms=0.8,spine=0.8");
  scaled("big torso", "spine=1.4,shoulders=1.3,hips=1.3");
  scaled("knee shift", "thigh=1.4,shin=0.8");
  file("other subject (07)", data / "cmu-mb" / "07_01.bvh");
  file("CC_Base", data / "cmu-ccbase" / "002_01.bvh");
  file("Bandai Namco", data / "bandai-namco" / "dataset-1_bow_proud_001.bvh");
  BenchBody hands{"short arms, hands absolute", "arms=0.7", {}, true, false,
                  "hands held at the source's hand positions by arms 0.7 times as long"};
  b.push_back(hands);
  BenchBody knee{"knee shift, source root height", "thigh=1.4,shin=0.8", {}, false, true,
                 "hips held at the source's height above the floor by legs of another length"};
  b.push_back(knee);
  return b;
}

std::vector<BenchMotion> builtin_bench_motions(const fs::path& data) {
  const std::vector<std::pair<std::string, std::string>> list = {
      {"walk 02_01", "02_01.bvh"}, {"run 02_03", "02_03.bvh"}, {"jump 02_04", "02_04.bvh"},
      {"dance 05_03", "05_03.bvh"}, {"cartwheel 49_06", "49_06.bvh"}};
  std::vector<BenchMotion> m;
  for (const auto& [name, f] : list)
    if (fs::exists(data / "cmu-mb" / f)) m.push_back({name, data / "cmu-mb" / f});
  return m;
}

std::vector<CommercialTrial> commercial_trials(const fs::path& data) {
  std::vector<CommercialTrial> t;
  std::error_code ec;
  const fs::path dir = data / "cmu-ccbase";
  if (!fs::is_directory(dir, ec)) return t;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string stem = e.path().stem().string();
    if (e.path().extension() != ".bvh" || stem.size() != 6 || stem[3] != '_' || stem[0] != '0') continue;
    const std::string trial = stem.substr(1);  // 002_01 <- 02_01
    const fs::path src = data / "cmu-mb" / (trial + ".bvh");
    const fs::path amc = data / "cmu-asfamc" / (trial + ".amc"), asf = data / "cmu-asfamc" / (trial.substr(0, 2) + ".asf");
    if (fs::exists(src)) t.push_back({stem, src, e.path(), {}});
    else if (fs::exists(amc) && fs::exists(asf)) t.push_back({stem, amc, e.path(), asf});
  }
  std::sort(t.begin(), t.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  return t;
}

SubjectSplit split_by_subject(const std::vector<MotionInput>& inputs) {
  std::set<std::string> subjects;
  for (const auto& in : inputs) subjects.insert(motion_subject(in.motion));
  SubjectSplit s;
  std::map<std::string, bool> to_solver;
  bool solver = true;
  for (const auto& sub : subjects) {
    (solver ? s.solver_subjects : s.judge_subjects).push_back(sub);
    to_solver[sub] = solver;
    solver = !solver;
  }
  for (const auto& in : inputs) (to_solver[motion_subject(in.motion)] ? s.solver_inputs : s.judge_inputs).push_back(in);
  return s;
}

}  // namespace vtmotion
