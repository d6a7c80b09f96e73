#pragma once
// A tiny SVG (and HTML) text writer: escaping, short numbers, elements with attribute strings.
// Coordinates are written with at most a given number of decimals and no trailing zeros, so
// pictures stay small; nothing here knows about motions.
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace vtmotion::svg {

// Escapes & < > " ' for XML/HTML text and attribute values.
std::string escape(std::string_view text);
// Appends v rounded to `decimals` digits after the point, without trailing zeros ("12.5", "3", "0";
// never "-0"). Non-finite values are written as 0 (callers must not pass them; this keeps files valid).
void append_number(std::string& out, double v, int decimals = 1);
std::string number(double v, int decimals = 1);
// "#rrggbb".
std::string hex_colour(std::uint8_t r, std::uint8_t g, std::uint8_t b);
// ` name="value"` with the value escaped.
std::string attr(std::string_view name, std::string_view value);
std::string attr(std::string_view name, double value, int decimals = 1);

// Writes one SVG document. Attribute arguments are pre-built strings such as attr("fill", "#000").
class Writer {
 public:
  Writer(double width, double height, std::string_view extra_attributes = {});
  // Opens <tag attrs> and remembers it; close() closes the innermost open tag.
  void open(std::string_view tag, std::string_view attrs = {});
  void close();
  // A self-closing element <tag attrs/>.
  void element(std::string_view tag, std::string_view attrs);
  void line(double x1, double y1, double x2, double y2, std::string_view attrs = {});
  void circle(double cx, double cy, double r, std::string_view attrs = {});
  void rect(double x, double y, double w, double h, std::string_view attrs = {});
  void path(std::string_view d, std::string_view attrs = {});
  // <text x y attrs>escaped content</text>.
  void text(double x, double y, std::string_view content, std::string_view attrs = {});
  // Appends text verbatim (must be well-formed markup).
  void raw(std::string_view markup);
  // Closes every open tag and the document; the writer is empty afterwards.
  std::string finish();
  int decimals = 1;  // for coordinates written by the helpers above

 private:
  struct NumericAttribute {
    const char* name;
    double value;
  };
  // <tag name="value"... attrs/> with the values written to `decimals`.
  void numeric_element(std::string_view tag, std::initializer_list<NumericAttribute> numbers, std::string_view attrs);
  std::string out_;
  std::vector<std::string> open_;
};

}  // namespace vtmotion::svg
