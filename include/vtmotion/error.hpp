#pragma once
// Errors carried out of the library: a location in a file and a plain message.
#include <stdexcept>
#include <string>

namespace vtmotion {

struct SourceLocation {
  std::string file;
  int line = 0;    // 1-based; 0 = unknown
  int column = 0;  // 1-based; 0 = unknown
};

// Thrown by every reader on bad content. what() is "file:line:column: message".
class ParseError : public std::runtime_error {
 public:
  ParseError(SourceLocation where, const std::string& message);
  const SourceLocation& where() const { return where_; }
  const std::string& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

// Thrown for invalid arguments or states that are not file content (bad frame range, unknown joint).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace vtmotion
