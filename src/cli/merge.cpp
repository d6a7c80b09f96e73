// vtmotion merge MODELS... -o MODEL: add region models (learned from shards) together.
#include <fmt/format.h>

#include <iostream>

#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "vtmotion/learn.hpp"

namespace vtmotion::cli {
namespace {

int run_merge(const std::vector<std::string>& inputs, const std::string& output) {
  refuse_output_over_inputs(output, inputs);
  for (std::size_t i = 0; i < inputs.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (same_file(inputs[i], inputs[k]))
        std::cerr << "warning: merging the model '" << inputs[k] << "' with itself ('" << inputs[i]
                  << "' is the same file): its counts are added twice\n";
  RegionModel merged = read_region_model(inputs.at(0));
  for (std::size_t i = 1; i < inputs.size(); ++i) {
    const RegionModel m = read_region_model(inputs[i]);
    try {
      merged.merge(m);
    } catch (const Error& e) {
      throw Error(inputs[i] + ": " + e.what());
    }
  }
  sort_model_joints(merged);
  merged.provenance.date = utc_timestamp();
  merged.provenance.tool_version = VTMOTION_VERSION;
  if (!merged.tolerance_fit.method.empty())
    std::cerr << "note: tolerances are not refitted by merging: each joint keeps the larger of the models' "
                 "tolerances (learn all inputs at once to fit them on every person)\n";
  write_region_model(merged, output);
  std::cout << fmt::format("merged {} models ({} files, {} frames, {} joints) -> {}\n", inputs.size(), merged.provenance.files,
                           merged.provenance.frames, merged.joints.size(), output);
  return 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "Add region models together (counts cell by cell; provenance frames and files add up, inputs are "
      "concatenated). All models must have the same bin size and the same references per joint. Region "
      "tolerances (fitted per person by learn) are not refitted: each joint keeps the larger one.");
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  app.add_option("MODELS", *inputs, "model files (JSON)")->required();
  app.add_option("-o,--output", *out, "the merged model file to write")->required();
  run = [=] { return run_merge(*inputs, *out); };
}
Register reg("merge", setup);

}  // namespace
}  // namespace vtmotion::cli
