// Benchmark rows as CSV (written by every shard, read back by --merge) and pooled per body and method.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "vtmotion/benchmark.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/error.hpp"

namespace vtmotion {

namespace {

const std::vector<std::string> kFixed = {"kind", "body", "motion", "method", "ok", "error", "frames", "seconds", "output"};

void put_field(std::string& out, std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) {
    out += s;
    return;
  }
  out += '"';
  for (char ch : s) {
    if (ch == '"') out += '"';
    out += ch;
  }
  out += '"';
}

void put_number(std::string& out, double v) {
  if (std::isfinite(v)) append_number(out, v);
}

// RFC 4180 records; throws ParseError with the line and column of a malformed quote.
std::vector<std::vector<std::string>> parse_csv(const std::string& text, const std::string& file) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, was_quoted = false;
  int line = 1, column = 0, quote_line = 0, quote_column = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    ++column;
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
          ++column;
        } else {
          quoted = false;
        }
      } else {
        if (ch == '\n') ++line, column = 0;
        field += ch;
      }
      continue;
    }
    if (ch == '"') {
      if (!field.empty() || was_quoted) throw ParseError({file, line, column}, "a quote inside an unquoted field");
      quoted = was_quoted = true;
      quote_line = line;
      quote_column = column;
    } else if (ch == ',') {
      row.push_back(std::move(field));
      field.clear();
      was_quoted = false;
    } else if (ch == '\n' || ch == '\r') {
      if (ch == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      row.push_back(std::move(field));
      field.clear();
      was_quoted = false;
      if (!(row.size() == 1 && row[0].empty())) rows.push_back(std::move(row));
      row.clear();
      ++line;
      column = 0;
    } else {
      if (was_quoted) throw ParseError({file, line, column}, "text after a closing quote");
      field += ch;
    }
  }
  if (quoted) throw ParseError({file, quote_line, quote_column}, "a quoted field is not closed");
  if (!field.empty() || !row.empty() || was_quoted) {
    row.push_back(std::move(field));
    rows.push_back(std::move(row));
  }
  return rows;
}

double parse_number(const std::string& s, const std::string& file, int line, int column) {
  if (s.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || !std::isfinite(v)) throw ParseError({file, line, column}, "not a number: '" + s + "'");
  return v;
}

bool is_max_column(const std::string& name) { return name.find("_max_") != std::string::npos || name.ends_with("_max"); }

}  // namespace

std::string bench_csv(const std::vector<BenchRow>& rows) {
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (const auto& r : rows)
    for (const auto& [k, v] : r.columns)
      if (seen.insert(k).second) names.push_back(k);
  std::string out;
  for (std::size_t i = 0; i < kFixed.size(); ++i) out += (i ? "," : "") + kFixed[i];
  for (const auto& n : names) {
    out += ',';
    put_field(out, n);
  }
  out += '\n';
  for (const auto& r : rows) {
    for (const std::string* s : {&r.kind, &r.body, &r.motion, &r.method}) {
      put_field(out, *s);
      out += ',';
    }
    out += r.ok ? "1," : "0,";
    put_field(out, r.error);
    out += ',' + std::to_string(r.frames) + ',';
    put_number(out, r.seconds);
    out += ',';
    put_field(out, r.output);
    for (const auto& n : names) {
      out += ',';
      put_number(out, r.value(n));
    }
    out += '\n';
  }
  return out;
}

std::vector<BenchRow> read_bench_csv(const std::string& text, const std::string& file) {
  const auto records = parse_csv(text, file);
  if (records.empty()) throw ParseError({file, 1, 1}, "empty file: no CSV header");
  const auto& header = records[0];
  if (header.size() < kFixed.size() || !std::equal(kFixed.begin(), kFixed.end(), header.begin()))
    throw ParseError({file, 1, 1}, "not a benchmark CSV: the header must start with kind,body,motion,method,ok,error,frames,seconds,output");
  std::vector<BenchRow> rows;
  for (std::size_t i = 1; i < records.size(); ++i) {
    const auto& rec = records[i];
    const int line = static_cast<int>(i) + 1;
    if (rec.size() != header.size())
      throw ParseError({file, line, 1}, "a row of " + std::to_string(rec.size()) + " fields under a header of " +
                                           std::to_string(header.size()));
    BenchRow r;
    r.kind = rec[0];
    r.body = rec[1];
    r.motion = rec[2];
    r.method = rec[3];
    if (rec[4] != "0" && rec[4] != "1") throw ParseError({file, line, 5}, "ok must be 0 or 1, not '" + rec[4] + "'");
    r.ok = rec[4] == "1";
    r.error = rec[5];
    r.frames = static_cast<int>(parse_number(rec[6].empty() ? "0" : rec[6], file, line, 7));
    r.seconds = parse_number(rec[7], file, line, 8);
    r.output = rec[8];
    for (std::size_t c = kFixed.size(); c < header.size(); ++c)
      r.columns.emplace_back(header[c], parse_number(rec[c], file, line, static_cast<int>(c) + 1));
    rows.push_back(std::move(r));
  }
  return rows;
}

std::vector<PooledRow> pool_bench_rows(const std::vector<BenchRow>& rows) {
  std::vector<PooledRow> out;
  std::map<std::tuple<std::string, std::string, std::string>, std::size_t> index;
  std::vector<std::map<std::string, std::pair<double, int>>> acc;
  std::vector<std::vector<std::string>> order;
  for (const auto& r : rows) {
    const auto key = std::make_tuple(r.kind, r.body, r.method);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, out.size()).first;
      out.push_back({r.kind, r.body, r.method, 0, 0, {}});
      acc.emplace_back();
      order.emplace_back();
    }
    PooledRow& p = out[it->second];
    ++p.cases;
    if (!r.ok) {
      ++p.failed;
      continue;
    }
    auto& a = acc[it->second];
    for (const auto& [k, v] : r.columns) {
      auto [slot, fresh] = a.try_emplace(k, is_max_column(k) ? -std::numeric_limits<double>::infinity() : 0.0, 0);
      if (fresh) order[it->second].push_back(k);
      if (!std::isfinite(v)) continue;
      if (is_max_column(k)) slot->second.first = std::max(slot->second.first, v);
      else slot->second.first += v;
      ++slot->second.second;
    }
  }
  for (std::size_t i = 0; i < out.size(); ++i)
    for (const auto& k : order[i]) {
      const auto& [sum, n] = acc[i][k];
      const double v = n == 0 ? std::numeric_limits<double>::quiet_NaN() : is_max_column(k) ? sum : sum / n;
      out[i].columns.emplace_back(k, v);
    }
  return out;
}

}  // namespace vtmotion
