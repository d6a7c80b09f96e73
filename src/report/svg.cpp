#include "vtmotion/svg.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "vtmotion/error.hpp"
#include "vtmotion/text.hpp"

namespace vtmotion::svg {

std::string escape(std::string_view text) {
  // Names are bytes: as UTF-8 (text.hpp), then XML's five characters escaped and the control
  // characters XML 1.0 forbids (all below 0x20 but tab, newline and carriage return) replaced by U+FFFD.
  const std::string utf8 = utf8_from_bytes(text);
  std::string out;
  out.reserve(utf8.size());
  for (char c : utf8) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') out += "\xEF\xBF\xBD";
        else out += c;
    }
  }
  return out;
}

void append_number(std::string& out, double v, int decimals) {
  if (!std::isfinite(v)) v = 0.0;
  if (decimals < 0) decimals = 0;
  if (decimals > 6) decimals = 6;
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  if (res.ec != std::errc()) {
    out += '0';
    return;
  }
  char* end = res.ptr;
  char* dot = nullptr;
  for (char* p = buf; p < end; ++p)
    if (*p == '.') dot = p;
  if (dot) {
    while (end > dot + 1 && end[-1] == '0') --end;
    if (end == dot + 1) end = dot;
  }
  std::string_view s(buf, static_cast<size_t>(end - buf));
  if (s == "-0") s = "0";
  out += s;
}

std::string number(double v, int decimals) {
  std::string s;
  append_number(s, v, decimals);
  return s;
}

std::string hex_colour(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", r, g, b);
  return buf;
}

std::string attr(std::string_view name, std::string_view value) {
  std::string s = " ";
  s += name;
  s += "=\"";
  s += escape(value);
  s += '"';
  return s;
}

std::string attr(std::string_view name, double value, int decimals) { return attr(name, number(value, decimals)); }

Writer::Writer(double width, double height, std::string_view extra_attributes) {
  out_ = "<svg xmlns=\"http://www.w3.org/2000/svg\"";
  out_ += attr("width", width, 0);
  out_ += attr("height", height, 0);
  out_ += " viewBox=\"0 0 ";
  append_number(out_, width, 0);
  out_ += ' ';
  append_number(out_, height, 0);
  out_ += '"';
  out_ += extra_attributes;
  out_ += ">\n";
}

void Writer::open(std::string_view tag, std::string_view attrs) {
  out_ += '<';
  out_ += tag;
  out_ += attrs;
  out_ += ">\n";
  open_.emplace_back(tag);
}

void Writer::close() {
  if (open_.empty()) throw Error("svg::Writer::close without an open element");
  out_ += "</";
  out_ += open_.back();
  out_ += ">\n";
  open_.pop_back();
}

void Writer::element(std::string_view tag, std::string_view attrs) {
  out_ += '<';
  out_ += tag;
  out_ += attrs;
  out_ += "/>\n";
}

void Writer::numeric_element(std::string_view tag, std::initializer_list<NumericAttribute> numbers, std::string_view attrs) {
  out_ += '<';
  out_ += tag;
  for (const NumericAttribute& a : numbers) {
    out_ += ' ';
    out_ += a.name;
    out_ += "=\"";
    append_number(out_, a.value, decimals);
    out_ += '"';
  }
  out_ += attrs;
  out_ += "/>\n";
}

void Writer::line(double x1, double y1, double x2, double y2, std::string_view attrs) {
  numeric_element("line", {{"x1", x1}, {"y1", y1}, {"x2", x2}, {"y2", y2}}, attrs);
}

void Writer::circle(double cx, double cy, double r, std::string_view attrs) {
  numeric_element("circle", {{"cx", cx}, {"cy", cy}, {"r", r}}, attrs);
}

void Writer::rect(double x, double y, double w, double h, std::string_view attrs) {
  numeric_element("rect", {{"x", x}, {"y", y}, {"width", w}, {"height", h}}, attrs);
}

void Writer::path(std::string_view d, std::string_view attrs) {
  out_ += "<path d=\"";
  out_ += escape(d);
  out_ += '"';
  out_ += attrs;
  out_ += "/>\n";
}

void Writer::text(double x, double y, std::string_view content, std::string_view attrs) {
  out_ += "<text x=\"";
  append_number(out_, x, decimals);
  out_ += "\" y=\"";
  append_number(out_, y, decimals);
  out_ += '"';
  out_ += attrs;
  out_ += '>';
  out_ += escape(content);
  out_ += "</text>\n";
}

void Writer::raw(std::string_view markup) { out_ += markup; }

std::string Writer::finish() {
  while (!open_.empty()) close();
  out_ += "</svg>\n";
  std::string s = std::move(out_);
  out_.clear();
  return s;
}

}  // namespace vtmotion::svg
