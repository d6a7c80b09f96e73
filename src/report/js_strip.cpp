// Comments and indentation out of JavaScript source, for embedding three.js in a page (view_page.hpp).
// A small lexer: strings, template literals (with ${...} nesting), regular-expression literals (told
// from division by the token before them) and comments; everything else is copied. Line breaks are
// kept (automatic semicolon insertion never changes), only leading and trailing blanks of a line and
// empty lines go.
#include <cctype>
#include <string>
#include <string_view>
#include <vector>

#include "vtmotion/error.hpp"
#include "vtmotion/view_page.hpp"

namespace vtmotion {
namespace {

bool is_ident(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '$' || static_cast<unsigned char>(c) >= 0x80; }

// Whether a '/' after the code emitted so far starts a regular expression (else it divides).
bool regex_allowed(const std::string& out) {
  std::size_t i = out.size();
  while (i > 0 && (out[i - 1] == ' ' || out[i - 1] == '\t' || out[i - 1] == '\n' || out[i - 1] == '\r')) --i;
  if (i == 0) return true;
  const char c = out[i - 1];
  if (c == ')' || c == ']' || c == '}') return false;
  if (!is_ident(c)) return true;  // an operator or punctuation
  std::size_t b = i;
  while (b > 0 && is_ident(out[b - 1])) --b;
  const std::string_view word(out.data() + b, i - b);
  for (const char* k : {"return", "typeof", "case", "do", "else", "in", "of", "new", "delete", "void", "throw",
                        "instanceof", "yield", "await"})
    if (word == k) return true;
  return false;
}

}  // namespace

std::string strip_javascript(std::string_view src) {
  std::string out;
  out.reserve(src.size());
  // Stack of open template literals; each holds the brace depth of its current ${ } expression
  // (-1 while inside the literal's text).
  std::vector<int> templates;
  const std::size_t n = src.size();
  std::size_t i = 0;
  bool line_start = true;
  auto end_line = [&] {
    while (!out.empty() && (out.back() == ' ' || out.back() == '\t')) out.pop_back();
    if (!out.empty() && out.back() != '\n') out += '\n';
    line_start = true;
  };
  auto copy_template_text = [&] {
    // Inside a template literal's text, from i; stops after the closing '`' or after "${".
    while (i < n) {
      const char c = src[i];
      if (c == '\\' && i + 1 < n) {
        out += c;
        out += src[i + 1];
        i += 2;
        continue;
      }
      if (c == '`') {
        out += c;
        ++i;
        templates.pop_back();
        return;
      }
      if (c == '$' && i + 1 < n && src[i + 1] == '{') {
        out += "${";
        i += 2;
        templates.back() = 0;
        return;
      }
      out += c;
      ++i;
    }
    throw Error("JavaScript: unterminated template literal");
  };
  while (i < n) {
    const char c = src[i];
    if (!templates.empty() && templates.back() < 0) {
      copy_template_text();
      line_start = false;
      continue;
    }
    if (c == '\n' || c == '\r') {
      end_line();
      ++i;
      continue;
    }
    if ((c == ' ' || c == '\t') && line_start) {
      ++i;
      continue;
    }
    line_start = false;
    if (c == '\'' || c == '"') {
      out += c;
      ++i;
      while (i < n && src[i] != c) {
        if (src[i] == '\n') throw Error("JavaScript: line break in a string");
        if (src[i] == '\\' && i + 1 < n) out += src[i++];
        out += src[i++];
      }
      if (i >= n) throw Error("JavaScript: unterminated string");
      out += src[i++];
      continue;
    }
    if (c == '`') {
      out += c;
      ++i;
      templates.push_back(-1);
      continue;
    }
    if (!templates.empty() && c == '{') {
      ++templates.back();
      out += c;
      ++i;
      continue;
    }
    if (!templates.empty() && c == '}') {
      ++i;
      if (templates.back() == 0) {
        out += '}';
        templates.back() = -1;  // back to the literal's text
      } else {
        --templates.back();
        out += '}';
      }
      continue;
    }
    if (c == '/' && i + 1 < n && src[i + 1] == '/') {
      while (i < n && src[i] != '\n' && src[i] != '\r') ++i;
      continue;
    }
    if (c == '/' && i + 1 < n && src[i + 1] == '*') {
      const std::size_t e = src.find("*/", i + 2);
      if (e == std::string_view::npos) throw Error("JavaScript: unterminated comment");
      const bool newline = src.substr(i, e - i).find('\n') != std::string_view::npos;
      i = e + 2;
      if (newline) {
        end_line();
      } else if (!out.empty() && is_ident(out.back()) && i < n && is_ident(src[i])) {
        out += ' ';
      }
      continue;
    }
    if (c == '/' && regex_allowed(out)) {
      out += c;
      ++i;
      bool in_class = false;
      while (i < n) {
        const char r = src[i];
        if (r == '\n') throw Error("JavaScript: line break in a regular expression");
        if (r == '\\' && i + 1 < n) {
          out += r;
          out += src[i + 1];
          i += 2;
          continue;
        }
        out += r;
        ++i;
        if (r == '[') in_class = true;
        else if (r == ']') in_class = false;
        else if (r == '/' && !in_class) break;
      }
      while (i < n && is_ident(src[i])) out += src[i++];  // flags
      continue;
    }
    out += c;
    ++i;
  }
  if (!templates.empty()) throw Error("JavaScript: unterminated template literal");
  end_line();
  return out;
}

}  // namespace vtmotion
