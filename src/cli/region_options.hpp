#pragma once
// Options shared by the region commands (check, plot, sample, view, retarget, validate): the model and
// the reference table it must follow.
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/arguments.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/region_model.hpp"

namespace vtmotion::cli {

// --table conditioned|paper for commands that judge with a model: which shipped model to use when no
// --model is given, and what a given model must follow.
inline CLI::Option* add_model_table_option(CLI::App& app, std::string& table) {
  return app
      .add_option("--table", table,
                  "reference frames to judge in: conditioned (the default well-conditioned table, "
                  "constraints/default-model.json) or paper (the paper's Table I, constraints/paper-model.json); "
                  "with --model, the model must follow it")
      ->check(CLI::IsMember({"conditioned", "paper"}));
}

// The model at `path`, or the shipped model of `table` ("" = the default) when path is empty. A given
// model that does not follow a given table is a usage error.
inline RegionModel load_model_or_default(const std::string& path, std::string* used = nullptr,
                                         const std::string& table = {}) {
  const ReferenceTable t = table.empty() ? ReferenceTable::conditioned : *parse_reference_table(table);
  if (!path.empty()) {
    if (used) *used = path;
    RegionModel m = read_region_model(path);
    if (!table.empty()) {
      const auto follows = model_reference_table(m);
      if (follows != t)
        throw UsageError("--table " + table + ": the model " + path + " follows " +
                         (follows ? "the " + std::string(to_string(*follows)) + " table" : std::string("neither table")));
    }
    return m;
  }
  const auto p = default_model_path({}, t);
  if (!p) return read_default_model(t);  // throws with the places searched
  if (used) *used = p->string();
  return read_region_model(*p);
}

}  // namespace vtmotion::cli
