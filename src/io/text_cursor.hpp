#pragma once
// A cursor over text that knows its line and column, for readers that report file:line:column.
#include <cctype>
#include <charconv>
#include <cmath>
#include <string>
#include <string_view>

#include "vtmotion/error.hpp"

namespace vtmotion::detail {

// Case-insensitive ASCII comparison (keywords of the text formats).
inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

class TextCursor {
 public:
  TextCursor(std::string_view text, const std::string& file) : text_(text), file_(file) {
    if (text_.size() >= 3 && static_cast<unsigned char>(text_[0]) == 0xEF && static_cast<unsigned char>(text_[1]) == 0xBB &&
        static_cast<unsigned char>(text_[2]) == 0xBF) {
      pos_ = 3;
      line_start_ = 3;
    }
  }

  bool at_end() const { return pos_ >= text_.size(); }
  size_t pos() const { return pos_; }
  size_t remaining() const { return text_.size() - pos_; }
  const char* ptr() const { return text_.data() + pos_; }
  const char* end_ptr() const { return text_.data() + text_.size(); }
  std::string_view text() const { return text_; }
  SourceLocation here() const { return location_of(pos_); }
  SourceLocation location_of(size_t p) const {
    // Valid for positions on the current line (p >= line_start_).
    return {file_, line_, static_cast<int>(p - line_start_) + 1};
  }
  [[noreturn]] void fail(const std::string& message) const { throw ParseError(here(), message); }
  [[noreturn]] void fail_at(size_t p, const std::string& message) const { throw ParseError(location_of(p), message); }

  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

  // Skips spaces and tabs (not newlines).
  void skip_blanks() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
  }
  // Skips all whitespace including newlines.
  void skip_whitespace() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        newline();
      } else if (is_space(c)) {
        ++pos_;
      } else {
        break;
      }
    }
  }
  bool at_line_end() const { return pos_ >= text_.size() || text_[pos_] == '\n'; }
  // Consumes the newline at the cursor (if any).
  void newline() {
    if (pos_ < text_.size() && text_[pos_] == '\n') {
      ++pos_;
      ++line_;
      line_start_ = pos_;
    }
  }
  // Next run of non-whitespace on the current line; empty at line end.
  std::string_view token() {
    skip_blanks();
    const std::string_view t = peek_token();
    pos_ += t.size();
    return t;
  }
  // The token() that follows the cursor, without consuming it.
  std::string_view peek_token() const {
    size_t b = pos_;
    while (b < text_.size() && is_space(text_[b])) ++b;
    size_t e = b;
    while (e < text_.size() && text_[e] != '\n' && !is_space(text_[e])) ++e;
    return text_.substr(b, e - b);
  }
  // The rest of the current line, trimmed.
  std::string_view rest_of_line() {
    skip_blanks();
    const size_t b = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    size_t e = pos_;
    while (e > b && is_space(text_[e - 1])) --e;
    return text_.substr(b, e - b);
  }
  // Moves forward to p, which must lie on the current line (no '\n' in [ptr(), p)).
  void skip_to(const char* p) { pos_ = static_cast<size_t>(p - text_.data()); }
  void skip_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    newline();
  }

 private:
  std::string_view text_;
  const std::string& file_;
  size_t pos_ = 0;
  size_t line_start_ = 0;
  int line_ = 1;
};

// Skips one leading '+' unless a sign follows it: std::from_chars takes '-' but not '+', and "+-5"
// must stay bad text rather than become -5.
inline const char* skip_leading_plus(const char* b, const char* e) {
  return (b != e && *b == '+' && (b + 1 == e || (b[1] != '-' && b[1] != '+'))) ? b + 1 : b;
}

// Parses a whole token as a finite double (accepts a leading '+'). Returns false on bad text.
inline bool parse_double(std::string_view tok, double& out) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  b = skip_leading_plus(b, e);
  if (b == e) return false;
  auto r = std::from_chars(b, e, out, std::chars_format::general);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(out);
}

// Describes why a token is not a usable number.
inline std::string bad_number_message(std::string_view tok) {
  double v;
  const char* b = tok.data();
  const char* e = b + tok.size();
  b = skip_leading_plus(b, e);
  auto r = std::from_chars(b, e, v, std::chars_format::general);
  if (r.ec == std::errc() && r.ptr == e && !std::isfinite(v)) return "non-finite number '" + std::string(tok) + "'";
  if (r.ec == std::errc::result_out_of_range) return "number '" + std::string(tok) + "' is out of range";
  return "expected a number, found '" + std::string(tok.substr(0, 40)) + "'";
}

}  // namespace vtmotion::detail
