#include "vtmotion/error.hpp"

namespace vtmotion {
namespace {
std::string format(const SourceLocation& w, const std::string& m) {
  std::string s = w.file.empty() ? std::string("<input>") : w.file;
  if (w.line > 0) {
    s += ':' + std::to_string(w.line);
    if (w.column > 0) s += ':' + std::to_string(w.column);
  }
  return s + ": " + m;
}
}  // namespace

ParseError::ParseError(SourceLocation where, const std::string& message)
    : std::runtime_error(format(where, message)), where_(std::move(where)), message_(message) {}

}  // namespace vtmotion
