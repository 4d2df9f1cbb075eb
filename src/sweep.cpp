#include "blowout/sweep.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <mutex>
#include <new>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>
#include <system_error>
#include <thread>
#include <type_traits>

#include "blowout/atomic_dir.hpp"
#include "blowout/limits.hpp"
#include "blowout/output.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "blowout/version.hpp"
#include "did_you_mean.hpp"
#include "input_file.hpp"
#include "scenario_toml.hpp"

namespace blowout {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

using detail::shortest;

// ---------------------------------------------------------------------------------------
// CSV: every cell quoted when it needs to be (RFC 4180) and read back whole, newlines in
// quoted cells included.

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// Splits one CSV record (its text without the final newline) into its cells.
std::vector<std::string> csv_split(const std::string& record) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < record.size(); ++i) {
    const char c = record[i];
    if (quoted) {
      if (c == '"' && i + 1 < record.size() && record[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

// The records of a CSV file, one at a time: a record ends at a newline outside quotes.
// A last record without its newline (cut short by a kill) is not returned.
class CsvReader {
 public:
  explicit CsvReader(std::istream& in, std::uint64_t offset = 0, std::uint64_t end = UINT64_MAX)
      : in_(in), pos_(offset), good_(offset), end_(end) {}
  bool next(std::string& record) {
    record.clear();
    if (pos_ >= end_) return false;
    std::string line;
    bool quoted = false;
    line_ = lines_ + 1;
    for (bool first = true;; first = false) {
      if (!std::getline(in_, line)) return false;
      const bool terminated = !in_.eof();
      pos_ += line.size() + (terminated ? 1 : 0);
      ++lines_;
      if (!first) record += '\n';
      record += line;
      for (char c : line)
        if (c == '"') quoted = !quoted;
      if (!terminated) return false;  // cut short
      if (!quoted) break;
    }
    good_ = pos_;
    return true;
  }
  // Bytes up to the end of the last whole record.
  std::uint64_t good_bytes() const { return good_; }
  // The line the last record starts on (counted from the offset, the first line 1).
  std::uint64_t line() const { return line_; }

 private:
  std::istream& in_;
  std::uint64_t pos_, good_, end_;
  std::uint64_t lines_ = 0, line_ = 0;
};

// The case number of a row ("17,..."), or -1.
long case_of(const std::string& row) {
  long k = -1;
  const auto [p, ec] = std::from_chars(row.data(), row.data() + row.size(), k);
  if (ec != std::errc() || p == row.data() + row.size() || *p != ',' || k < 0) return -1;
  return k;
}

// Appends text to a file descriptor; errno on failure.
bool write_all(int fd, const std::string& text) {
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = ENOSPC;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// A file written through a buffer, checked at every write.
class CsvWriter {
 public:
  explicit CsvWriter(fs::path path, bool append) : path_(std::move(path)) {
    fd_ =
        ::open(path_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (append ? O_APPEND : O_TRUNC), 0666);
    if (fd_ < 0) fail();
  }
  ~CsvWriter() {
    if (fd_ >= 0) ::close(fd_);
  }
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  // One whole row a write(2) (so a kill cuts at most the last row), or buffered.
  void line(const std::string& text, bool now) {
    buf_ += text;
    buf_ += '\n';
    if (now || buf_.size() > (1u << 16)) flush();
  }
  void flush() {
    if (!write_all(fd_, buf_)) fail();
    buf_.clear();
  }
  void close() {
    flush();
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail();
  }

 private:
  [[noreturn]] void fail() {
    const int e = errno;
    throw InputError(path_.string() + ": cannot write output file: " + errno_text(e));
  }
  fs::path path_;
  int fd_ = -1;
  std::string buf_;
};

// ---------------------------------------------------------------------------------------
// The sweep file.

// A whole number where the sweep file counts (samples, seed, a range's count): a TOML
// integer, or a float without a fraction (2.0) within the 64-bit integers, as the
// scenario's counting keys take them.
std::optional<std::int64_t> whole_number(const toml::node& n) {
  if (const auto* i = n.as_integer()) return i->get();
  if (const auto* f = n.as_floating_point()) {
    const double v = f->get();
    if (v == std::floor(v) && v >= -0x1p63 && v < 0x1p63) return static_cast<std::int64_t>(v);
  }
  return std::nullopt;
}

// A node's value as it goes into a results column.
std::string cell(const toml::node& n) {
  if (const auto* s = n.as_string()) return s->get();
  if (const auto* f = n.as_floating_point()) return shortest(f->get());
  if (const auto* i = n.as_integer()) return std::to_string(i->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  return detail::repr(n);
}

// Counter-based random numbers: case k's draws depend on (seed, k) only, so the
// results do not depend on the threads, the shards or the order of the cases.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class CaseRng {
 public:
  CaseRng(std::uint64_t seed, std::uint64_t k)
      : state_(splitmix64(seed) ^ splitmix64(k + 0x632BE59BD9B4E019ull)) {}
  // Uniform in (0, 1).
  double uniform() {
    state_ = splitmix64(state_);
    return (static_cast<double>(state_ >> 11) + 0.5) * 0x1.0p-53;
  }
  // Standard normal (Box-Muller).
  double normal() {
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t state_;
};

struct GridAxis {
  std::string key;
  toml::array values;
  toml::array given;  // the values as written, for the cells, where they differ (tyre files)
  std::string where;  // file:line:col of the entry
};

// Where value i of a grid axis came from, for messages: "FILE:L:C: [grid] KEY = VALUE".
std::string grid_origin(const GridAxis& ax, std::size_t i) {
  return ax.where + ": [grid] " + ax.key + " = " +
         detail::repr(ax.given.empty() ? *ax.values.get(i) : *ax.given.get(i));
}

constexpr const char* kTyreFileKeys[] = {"tyre.front.tir_file", "tyre.rear.tir_file"};
bool is_tyre_file_key(std::string_view key) {
  return std::find(std::begin(kTyreFileKeys), std::end(kTyreFileKeys), key) !=
         std::end(kTyreFileKeys);
}

// A tyre file named relative to the file that names it is found beside that file. The
// node's source (which the scenario loader reads for that) does not survive the copies
// every case makes (toml++ copies no source), so the name is made absolute once.
void resolve_tyre_file(toml::node& n, const fs::path& dir) {
  auto* file = n.as_string();
  if (!file) return;
  const std::string name = file->get();
  if (!name.empty() && name.rfind("builtin:", 0) != 0 && fs::path(name).is_relative())
    *file = fs::absolute(dir / name).lexically_normal().string();
}

struct RandomAxis {
  std::string key;
  bool normal = false;
  double a = 0.0, b = 0.0;  // uniform [a, b], or normal (mean a, sd b)
  std::string where;
};

// A parsed, validated sweep: the expansion of a sweep file into its cases.
struct Sweep {
  std::string name;
  detail::TomlDoc base;            // the base scenario with the [scenario] overrides
  std::vector<GridAxis> grid;      // in file order: the last varies fastest
  std::vector<RandomAxis> random;  // in file order
  long samples = 1;
  std::int64_t seed = 0;
  long total = 1;    // cases (grid points x samples), at most kMaxSweepCases
  std::string hash;  // identifies the sweep for --resume and merge
  std::vector<std::string> columns() const {
    std::vector<std::string> c;
    for (const auto& g : grid) c.push_back(g.key);
    for (const auto& r : random) c.push_back(r.key);
    return c;
  }
};

std::string fnv1a(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string slurp(const fs::path& p) {
  return detail::read_input_file(p.string(), "sweep file");
}

[[noreturn]] void bad(const toml::node& n, const std::string& what) {
  throw InputError(detail::location_of(n.source()) + ": " + what);
}

// A scenario key of the schema, or an error with the closest one.
void check_key(const std::string& key, const toml::node& n, const char* section) {
  const auto keys = scenario_keys();
  if (std::find(keys.begin(), keys.end(), key) != keys.end()) return;
  bad(n, std::string("[") + section + "] \"" + detail::shown(key) + "\": unknown scenario key" +
             detail::did_you_mean(key, keys) +
             " (keys are written section.key, as in scenarios/example.toml)");
}

// Each key once in a section: "initial.speed_mps" (quoted), initial.speed_mps (dotted)
// and speed_mps under [grid.initial] are one scenario key, though TOML sees different keys
// (entries in file order, as scenario_entries gives them: the second spelling is named).
void check_once(const std::vector<std::pair<std::string, const toml::node*>>& entries,
                const char* section) {
  std::map<std::string, const toml::node*, std::less<>> first;
  for (const auto& [key, n] : entries) {
    const auto [it, inserted] = first.emplace(key, n);
    if (!inserted)
      bad(*n, std::string("[") + section + "] \"" + detail::shown(key) +
                  "\": already given on line " + std::to_string(it->second->source().begin.line) +
                  " (quoted or not, it is the same key); each key may be given once");
  }
}

double number_of(const toml::node& n, const std::string& what) {
  if (const auto* f = n.as_floating_point())
    if (std::isfinite(f->get())) return f->get();
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  bad(n, what + ": expected a finite number, got " + detail::repr(n));
}

// Applies every leaf of an inline [scenario] table to the document.
void apply_table(detail::TomlDoc& doc, const toml::table& t, const std::string& prefix) {
  for (const auto& [k, node] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = node.as_table())
      apply_table(doc, *sub, key);
    else
      detail::set_value(doc, key, node, detail::location_of(node.source()));
  }
}

// A value of a range, at most 15 significant digits: 0.6, not 0.6000000000000001.
double range_value(double from, double to, std::int64_t i, std::int64_t count) {
  if (i == 0) return from;
  if (i == count - 1) return to;
  const double f = static_cast<double>(i) / static_cast<double>(count - 1);
  // to - from overflows for ends near the largest doubles: then the weighted mean (the
  // usual form keeps the values of existing sweeps to the bit).
  const double span = to - from;
  const double v = std::isfinite(span)
                       ? from + span * static_cast<double>(i) / static_cast<double>(count - 1)
                       : from * (1.0 - f) + to * f;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return std::strtod(buf, nullptr);
}

// The document of case k: the base plus this case's grid values and draws.
detail::TomlDoc case_doc(const Sweep& sw, long k, std::vector<std::string>* cells) {
  detail::TomlDoc doc = sw.base;
  long g = k / sw.samples;
  std::vector<std::size_t> idx(sw.grid.size());
  for (std::size_t a = sw.grid.size(); a-- > 0;) {
    const long n = static_cast<long>(sw.grid[a].values.size());
    idx[a] = static_cast<std::size_t>(g % n);
    g /= n;
  }
  for (std::size_t a = 0; a < sw.grid.size(); ++a) {
    const GridAxis& ax = sw.grid[a];
    const toml::node& v = *ax.values.get(idx[a]);
    detail::set_value(doc, ax.key, v, grid_origin(ax, idx[a]));
    if (cells) cells->push_back(cell(ax.given.empty() ? v : *ax.given.get(idx[a])));
  }
  CaseRng rng(static_cast<std::uint64_t>(sw.seed), static_cast<std::uint64_t>(k));
  for (const auto& r : sw.random) {
    const double v = r.normal ? r.a + r.b * rng.normal() : r.a + (r.b - r.a) * rng.uniform();
    detail::set_value(doc, r.key, toml::value<double>(v),
                      r.where + ": [random] " + r.key + " drew " + shortest(v));
    if (cells) cells->push_back(shortest(v));
  }
  return doc;
}

// Parses and validates a sweep file: every value of every axis (both ends of a uniform
// draw, the mean of a normal one) makes a valid scenario with the base, and the number
// of cases is counted without overflow and bounded, before any case runs.
// A run bound broken by a value: the message says where the value came from.
void check_bounds(const Scenario& s, const std::string& origin) {
  try {
    check_run_bounds(s);
  } catch (const InputError& e) {
    throw InputError(origin + ": " + e.what());
  }
}

// The sweep of a parsed sweep table: `where` names it in messages (its file), `dir` is
// where a relative base is found, `name` its default name, `identity` the text that
// identifies it (the file's text: its hash guards --resume and merge).
Sweep parse_sweep_table(const toml::table& root, const std::string& where, const fs::path& dir,
                        const std::string& name, std::string identity) {
  Sweep sw;
  sw.name = name;
  static const std::vector<std::string> kTop = {"base",     "name", "description",
                                                "scenario", "grid", "random"};
  for (const auto& [k, node] : root) {
    const std::string key(k.str());
    if (std::find(kTop.begin(), kTop.end(), key) != kTop.end()) continue;
    throw InputError(detail::location_of(k.source()) + ": unknown key '" + key +
                     "' in a sweep file" + detail::did_you_mean(key, kTop) +
                     " (allowed: base, name, description, [scenario], [grid], [random])");
  }
  if (const toml::node* n = root.get("name")) {
    if (!n->is_string()) bad(*n, "name: expected a string");
    sw.name = n->as_string()->get();
  }

  // The base scenario, then the inline overrides.
  sw.base.default_name = sw.name;
  if (const toml::node* n = root.get("base")) {
    if (!n->is_string()) bad(*n, "base: expected the path of a scenario file (a string)");
    if (n->as_string()->get().empty()) bad(*n, "base: empty path; give a scenario file");
    const fs::path base = dir / n->as_string()->get();
    // A base that cannot be read is named at the sweep file's line; an error inside it, at
    // its own.
    std::string text;
    try {
      text = detail::read_input_file(base.string(), "scenario file");
    } catch (const InputError& e) {
      bad(*n, std::string("base: ") + e.what());
    }
    sw.base.root = detail::parse_toml_text(text, base.string());
    // A tyre file named relative to the base is found beside it.
    for (const char* key : kTyreFileKeys)
      if (toml::node* f = sw.base.root.at_path(key).node())
        resolve_tyre_file(*f, base.parent_path());
    identity += "\n--base--\n" + text;
  }
  if (const toml::node* n = root.get("scenario")) {
    if (!n->is_table()) bad(*n, "[scenario]: expected a table of scenario keys");
    check_once(detail::scenario_entries(*n->as_table()), "scenario");
    apply_table(sw.base, *n->as_table(), "");
    // One named in the sweep file ([scenario], [grid]) is found beside the sweep file.
    for (const auto& [key, node] : detail::scenario_entries(*n->as_table()))
      if (is_tyre_file_key(key))
        if (toml::node* f = sw.base.root.at_path(key).node()) resolve_tyre_file(*f, dir);
  }
  // The shape of every axis first (cheap), then the count, then every value.
  if (const toml::node* n = root.get("grid")) {
    if (!n->is_table()) bad(*n, "[grid]: expected a table of \"section.key\" = values");
    const auto entries = detail::scenario_entries(*n->as_table());
    check_once(entries, "grid");
    for (const auto& [key, np] : entries) {
      const toml::node& node = *np;
      GridAxis ax;
      ax.key = key;
      ax.where = detail::location_of(node.source());
      check_key(ax.key, node, "grid");
      if (const toml::array* arr = node.as_array()) {
        if (arr->empty()) bad(node, "[grid] \"" + ax.key + "\": empty list of values");
        ax.values = *arr;
      } else if (const toml::table* range = node.as_table()) {
        for (const auto& [rk, rn] : *range)
          if (rk.str() != "from" && rk.str() != "to" && rk.str() != "count")
            bad(rn, "[grid] \"" + ax.key + "\": unknown range key '" + std::string(rk.str()) +
                        "'; a range is { from = FIRST, to = LAST, count = N }");
        const toml::node *f = range->get("from"), *t = range->get("to"), *c = range->get("count");
        if (!f || !t || !c)
          bad(node,
              "[grid] \"" + ax.key +
                  "\": a range needs from, to and count: { from = 15.0, to = 40.0, count = 11 }");
        const double from = number_of(*f, "[grid] \"" + ax.key + "\" from"),
                     to = number_of(*t, "[grid] \"" + ax.key + "\" to");
        const std::optional<std::int64_t> whole = whole_number(*c);
        if (!whole)
          bad(*c, "[grid] \"" + ax.key + "\" count: expected a whole number >= 1, got " +
                      detail::repr(*c));
        const std::int64_t count = *whole;
        if (count < 1)
          bad(*c, "[grid] \"" + ax.key + "\": empty range (count = " + std::to_string(count) +
                      "; it must be >= 1)");
        if (count > kMaxGridCount)
          bad(*c, "[grid] \"" + ax.key + "\": count " + std::to_string(count) +
                      " too large (at most " + std::to_string(kMaxGridCount) + ")");
        for (std::int64_t i = 0; i < count; ++i)
          ax.values.push_back(range_value(from, to, i, count));
      } else {
        bad(node,
            "[grid] \"" + ax.key +
                "\": expected a list of values [a, b, ...] or a range { from = , to = , count = }");
      }
      if (is_tyre_file_key(ax.key)) {
        ax.given = ax.values;
        for (toml::node& v : ax.values) resolve_tyre_file(v, dir);
      }
      sw.grid.push_back(std::move(ax));
    }
  }

  const toml::node* random_node = root.get("random");
  if (random_node) {
    if (!random_node->is_table())
      bad(*random_node,
          "[random]: expected a table with samples, seed and \"section.key\" = distributions");
    const auto entries = detail::scenario_entries(*random_node->as_table());
    check_once(entries, "random");
    for (const auto& [key, np] : entries) {
      const toml::node& node = *np;
      if (key == "samples") {
        const std::optional<std::int64_t> whole = whole_number(node);
        if (!whole || *whole < 1)
          bad(node, "[random] samples: expected a whole number >= 1, got " + detail::repr(node));
        sw.samples = static_cast<long>(*whole);
        continue;
      }
      if (key == "seed") {
        const std::optional<std::int64_t> whole = whole_number(node);
        if (!whole) bad(node, "[random] seed: expected a whole number, got " + detail::repr(node));
        sw.seed = *whole;
        continue;
      }
      check_key(key, node, "random");
      RandomAxis ax;
      ax.key = key;
      ax.where = detail::location_of(node.source());
      const std::string shape =
          "[random] \"" + key +
          "\": bad distribution; expected { uniform = [low, high] } or { normal = [mean, sd] }";
      const toml::table* d = node.as_table();
      if (!d || d->size() != 1) bad(node, shape);
      const auto entry = d->begin();
      const std::string dist(entry->first.str());
      const toml::array* p = entry->second.as_array();
      if ((dist != "uniform" && dist != "normal") || !p || p->size() != 2) bad(node, shape);
      ax.normal = dist == "normal";
      ax.a = number_of(*p->get(0), "[random] \"" + key + "\"");
      ax.b = number_of(*p->get(1), "[random] \"" + key + "\"");
      if (!ax.normal && !(ax.a < ax.b))
        bad(node, "[random] \"" + key + "\": uniform needs low < high, got [" + shortest(ax.a) +
                      ", " + shortest(ax.b) + "]");
      if (ax.normal && !(ax.b > 0))
        bad(node, "[random] \"" + key + "\": normal needs sd > 0, got " + shortest(ax.b));
      // A draw gives fractions: a count (whole numbers only) would fail in every case.
      if (const Range* whole = detail::whole_number_range(key))
        bad(node, "[random] \"" + key + "\": takes whole numbers only (" + whole->describe() +
                      "), and a " + dist +
                      " draw gives fractions; draws are allowed over keys that take any number "
                      "in a range (vary this one in [grid], e.g. [1, 2, 3])");
      for (const auto& g : sw.grid)
        if (g.key == key)
          bad(node, "[random] \"" + key + "\": the key is already varied in [grid]");
      sw.random.push_back(ax);
    }
    if (sw.random.empty() && sw.samples > 1)
      bad(*random_node, "[random]: samples given but no key to draw");
  }

  // The number of cases, checked: the product of the grid sizes and the samples.
  std::string product;
  bool over = false;
  sw.total = 1;
  for (const auto& g : sw.grid) {
    const long n = static_cast<long>(g.values.size());
    product += std::to_string(n) + " x ";
    over = over || __builtin_mul_overflow(sw.total, n, &sw.total) || sw.total > kMaxSweepCases;
  }
  product += std::to_string(sw.samples) + " (samples)";
  over =
      over || __builtin_mul_overflow(sw.total, sw.samples, &sw.total) || sw.total > kMaxSweepCases;
  if (over)
    throw InputError(where + ": too many cases: " + product + " is more than " +
                     std::to_string(kMaxSweepCases) + ", the most a sweep may have");

  // Each value of each axis must make a valid scenario with the base: alone, or else in
  // one of the first kCasesTried cases that have it, so that keys that only go together
  // (a tyre model and its .tir file) can be varied together. The cases tried count the
  // coupled axes (those with a value that is not valid alone) fastest, then the others;
  // the draws stay at their mean or low end. If none is valid, the error is the first of
  // those cases': it names the value that breaks it, this one or another axis's.
  constexpr int kCasesTried = 64;
  // Whether value v of `key` makes a valid scenario with the base alone.
  const auto valid_alone = [&](const std::string& key, const toml::node& v,
                               const std::string& origin) {
    detail::TomlDoc doc = sw.base;
    detail::set_value(doc, key, v, origin);
    try {
      check_bounds(detail::scenario_from(doc), origin);
    } catch (const InputError&) {
      return false;
    }
    return true;
  };
  // Where a draw's checked value came from: "FILE:L:C: [random] KEY mean 0.9".
  const auto random_origin = [](const RandomAxis& r, bool low, double x) {
    return r.where + ": [random] " + r.key +
           (r.normal ? " mean "
            : low    ? " low end "
                     : " high end ") +
           shortest(x);
  };
  std::vector<std::vector<bool>> grid_valid(sw.grid.size());
  std::vector<bool> coupled(sw.grid.size(), false);
  for (std::size_t a = 0; a < sw.grid.size(); ++a)
    for (std::size_t i = 0; i < sw.grid[a].values.size(); ++i) {
      grid_valid[a].push_back(
          valid_alone(sw.grid[a].key, *sw.grid[a].values.get(i), grid_origin(sw.grid[a], i)));
      if (!grid_valid[a].back()) coupled[a] = true;
    }
  // The first error of the first kCasesTried cases that have value v of `key` (v null:
  // any case, for the base), or nothing when one of them is valid.
  const auto error_in_cases = [&](const std::string& key, const toml::node* v,
                                  const std::string& origin) -> std::optional<InputError> {
    std::vector<std::size_t> idx(sw.grid.size(), 0);
    std::optional<InputError> first_error;
    for (int tried = 0; tried < kCasesTried; ++tried) {
      detail::TomlDoc c = sw.base;
      for (std::size_t a = 0; a < sw.grid.size(); ++a)
        if (sw.grid[a].key != key)
          detail::set_value(c, sw.grid[a].key, *sw.grid[a].values.get(idx[a]),
                            grid_origin(sw.grid[a], idx[a]));
      for (const auto& r : sw.random)
        if (r.key != key)
          detail::set_value(c, r.key, toml::value<double>(r.a), random_origin(r, true, r.a));
      if (v) detail::set_value(c, key, *v, origin);
      // A key of the base file (no line left in the copies), a run bound's included, is
      // named at the value tried.
      c.fallback_origin = origin;
      try {
        detail::check_run_bounds_in(c, detail::scenario_from(c));
        return std::nullopt;
      } catch (const InputError& e) {
        if (!first_error) first_error = e;
      }
      // The next case: the other axes counted, the coupled ones fastest (the last first),
      // then the others.
      bool next = false;
      for (const bool counting_coupled : {true, false})
        for (std::size_t a = sw.grid.size(); !next && a-- > 0;) {
          if (sw.grid[a].key == key || coupled[a] != counting_coupled) continue;
          next = ++idx[a] < sw.grid[a].values.size();
          if (!next) idx[a] = 0;
        }
      if (!next) break;
    }
    return first_error;
  };
  const auto in_some_case = [&](const std::string& key, const toml::node& v,
                                const std::string& origin) {
    if (auto e = error_in_cases(key, &v, origin)) throw *e;
  };
  // The base with the [scenario] keys likewise: valid alone, or else in one of the first
  // kCasesTried cases (road.start_m = 500 in [scenario] with speeds of 40 and 50 m/s in
  // [grid]); if none is valid, the error is its own (at the [scenario] key's line).
  try {
    check_bounds(detail::scenario_from(sw.base), where + ": the base scenario");
  } catch (const InputError&) {
    if (error_in_cases("", nullptr, where + ": the base scenario")) throw;
  }
  for (std::size_t a = 0; a < sw.grid.size(); ++a)
    for (std::size_t i = 0; i < sw.grid[a].values.size(); ++i)
      if (!grid_valid[a][i])
        in_some_case(sw.grid[a].key, *sw.grid[a].values.get(i), grid_origin(sw.grid[a], i));
  for (const auto& ax : sw.random)
    for (const bool low : {true, false}) {
      if (!low && ax.normal) break;  // a normal draw: its mean only
      const double x = low ? ax.a : ax.b;
      const toml::value<double> v(x);
      const std::string origin = random_origin(ax, low, x);
      if (!valid_alone(ax.key, v, origin)) in_some_case(ax.key, v, origin);
    }
  sw.hash = fnv1a(identity);
  return sw;
}

// relative_to: where the file's relative paths are found (null: beside the file).
Sweep parse_sweep(const fs::path& file, const fs::path* relative_to = nullptr) {
  return parse_sweep_table(detail::read_toml_file(file.string(), "sweep file"), file.string(),
                           relative_to ? *relative_to : file.parent_path(), file.stem().string(),
                           slurp(file));
}

// ---------------------------------------------------------------------------------------
// Rows.

// Appends ",field" (two appends: GCC 12 warns falsely on "," + string, PR 105329).
void add(std::string& row, const std::string& field) {
  row += ',';
  row += field;
}

// The columns after the metrics, in results.csv's order.
constexpr const char* kTailColumns[] = {"status", "error", "warnings"};

std::string header(const Sweep& sw) {
  std::string h = "case";
  for (const auto& c : sw.columns()) add(h, csv_field(c));
  for_each_metric(Metrics{}, [&h](const char* name, const auto&) { add(h, name); });
  for (const char* c : kTailColumns) add(h, c);
  return h;
}

std::size_t metric_count() {
  std::size_t n = 0;
  for_each_metric(Metrics{}, [&n](const char*, const auto&) { ++n; });
  return n;
}

// The metric cells of a row: numbers in full precision, an absent lane exit empty.
std::string metrics_cells(const Metrics& m) {
  std::string s;
  for_each_metric(m, [&s](const char*, const auto& v) {
    using T = std::decay_t<decltype(v)>;
    if constexpr (std::is_same_v<T, bool>)
      add(s, v ? "true" : "false");
    else if constexpr (std::is_same_v<T, std::optional<double>>)
      add(s, v ? shortest(*v) : std::string());
    else if constexpr (std::is_same_v<T, std::string_view>)
      add(s, std::string(v));
    else
      add(s, shortest(v));
  });
  return s;
}

// One finished case: its results row (without the newline).
struct CaseRow {
  long k = -1;
  bool ok = false;
  std::string text;
  std::optional<SweepCaseRun> run;    // kept when asked for (RunCasesOptions::keep_runs)
  std::vector<std::string> warnings;  // the scenario's, then the run's
};

// Runs case k. A case that fails (an invalid draw, a numerical failure) is a row with
// status "failed"; a failure to write its outputs (cases_dir) or to allocate is not a
// result of the case and is thrown. keep: the run (recorded) goes into the row.
CaseRow run_case(const Sweep& sw, long k, const fs::path* cases_dir, bool keep) {
  CaseRow row;
  row.k = k;
  row.text = std::to_string(k);
  std::vector<std::string> cells;
  std::string error, metrics;
  std::optional<Scenario> s;
  RunResult r;
  try {
    const detail::TomlDoc doc = case_doc(sw, k, &cells);
    s = detail::scenario_from(doc);
    s->name = sw.name + "#" + std::to_string(k);
    row.warnings = scenario_warnings(*s);
    r = simulate(*s, {.record = cases_dir != nullptr || keep});
    row.warnings.insert(row.warnings.end(), r.warnings.begin(), r.warnings.end());
    metrics = metrics_cells(r.metrics);
    row.ok = true;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    error = e.what();
    metrics = std::string(metric_count(), ',');
  }
  if (row.ok && cases_dir) {
    // No scan for stale staging per case (quadratic in a large sweep): --resume removes
    // them all.
    StagedDir dir(*cases_dir / std::to_string(k), false);
    dir.write([&](const fs::path& d) { write_run_outputs(d, *s, r, row.warnings); });
    dir.commit();
  }
  if (row.ok && keep) row.run = SweepCaseRun{k, std::move(*s), std::move(r)};
  for (const auto& c : cells) add(row.text, csv_field(c));
  // A case that failed before its values were drawn still gets its columns.
  for (std::size_t c = cells.size(); c < sw.columns().size(); ++c) row.text += ",";
  row.text += metrics;
  row.text += row.ok ? ",ok," : ",failed,";
  row.text += csv_field(error);
  std::string joined;
  for (const auto& w : row.warnings) joined += (joined.empty() ? "" : kWarningSeparator) + w;
  add(row.text, csv_field(joined));
  return row;
}

// The cases to run: k = first + i * stride for i in [0, count), less those with skip[i].
struct CaseSet {
  long first = 0, stride = 1, count = 0;
  const std::vector<bool>* skip = nullptr;
};

struct RunCasesOptions {
  int jobs = 1;
  const fs::path* cases_dir = nullptr;      // write each case's outputs here
  bool keep_runs = false;                   // each row keeps its case's run (recorded)
  const std::atomic<bool>* stop = nullptr;  // set: hand out no more cases
  std::ostream* warnings = nullptr;         // threads that could not be started
};

// At most this many cases are run ahead of the first unfinished one (the rows waiting
// for it are kept in memory).
constexpr long kReorderWindow = 4096;

// Runs the cases on threads; emit(row) gets each finished case, in increasing case
// order, one call at a time. Stops handing out cases when *stop is set. The first
// exception of a case's outputs or of emit stops the run: it is rethrown when the
// running cases have finished, after the rows finished before it were emitted (an
// exception of emit: none after it). Returns the number of threads that ran.
int run_cases(const Sweep& sw, const CaseSet& set, const RunCasesOptions& opt,
              const std::function<void(CaseRow&&)>& emit) {
  std::mutex mu;
  std::condition_variable cv;
  long next_i = 0, emit_i = 0, todo = 0;
  std::map<long, CaseRow> pending;
  std::exception_ptr fatal;
  bool stopping = false, emit_failed = false;
  const auto skipped = [&](long i) { return set.skip && (*set.skip)[static_cast<std::size_t>(i)]; };
  for (long i = 0; i < set.count; ++i) todo += !skipped(i);
  const auto stop_asked = [&] { return stopping || (opt.stop && opt.stop->load()); };
  // Under the lock: emits the rows that are next in order.
  const auto drain = [&] {
    for (;;) {
      while (emit_i < set.count && skipped(emit_i)) ++emit_i;
      const auto it = pending.find(emit_i);
      if (it == pending.end()) return;
      CaseRow row = std::move(it->second);
      pending.erase(it);
      ++emit_i;
      emit(std::move(row));
    }
  };
  const auto fail = [&](std::exception_ptr e, bool in_emit) {
    if (!fatal) fatal = e;
    emit_failed = emit_failed || in_emit;
    stopping = true;
    cv.notify_all();
  };
  auto worker = [&] {
    for (;;) {
      long i;
      {
        std::unique_lock lock(mu);
        while (!stop_asked() && next_i - emit_i >= kReorderWindow)
          cv.wait_for(lock, std::chrono::milliseconds(100));
        if (stop_asked()) return;
        while (next_i < set.count && skipped(next_i)) ++next_i;
        if (next_i >= set.count) return;
        i = next_i++;
      }
      try {
        CaseRow row = run_case(sw, set.first + i * set.stride, opt.cases_dir, opt.keep_runs);
        const std::lock_guard lock(mu);
        pending.emplace(i, std::move(row));
        if (!emit_failed) {
          try {
            if (!fatal) drain();
          } catch (...) {
            fail(std::current_exception(), true);
          }
        }
        cv.notify_all();
      } catch (...) {
        const std::lock_guard lock(mu);
        fail(std::current_exception(), false);
        return;
      }
    }
  };
  const int want = static_cast<int>(std::min<long>(std::max(1, opt.jobs), std::max(1L, todo)));
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(want));
  std::string why;
  for (int j = 0; j < want; ++j) {
    try {
      pool.emplace_back(worker);
    } catch (const std::system_error& e) {
      why = e.what();
      break;
    }
  }
  const int started = static_cast<int>(pool.size());
  if (started < want && opt.warnings)
    *opt.warnings << "blowout: warning: could start only " << started << " of " << want
                  << " threads (" << why << "); running on " << std::max(1, started) << "\n"
                  << std::flush;
  if (pool.empty()) worker();  // this thread, then
  for (auto& th : pool) th.join();
  // The rows finished after a gap (a stop, a failure): still in increasing order.
  if (!emit_failed) {
    try {
      while (!pending.empty()) {
        CaseRow row = std::move(pending.begin()->second);
        pending.erase(pending.begin());
        emit(std::move(row));
      }
    } catch (...) {
      if (!fatal) fatal = std::current_exception();
    }
  }
  if (fatal) std::rethrow_exception(fatal);
  return std::max(1, started);
}

// ---------------------------------------------------------------------------------------
// Results files.

// A results file read for its cases: the header checked, each whole row's case; rows in
// increasing case order form a run (a session of the sweep appends one).
struct Scan {
  std::vector<std::uint64_t> run_starts;  // byte offsets
  std::uint64_t good_bytes = 0;           // up to the end of the last whole row
  std::uint64_t rows = 0;
};

// Said of every flaw of a file the program writes.
constexpr const char* kDoNotEdit = " (the file is written by blowout sweep; do not edit it)";

// A metric's cell in an ok case's row as metrics_cells writes it, or what it should be.
template <class T>
std::optional<std::string> metric_cell_error(const std::string& cell) {
  if constexpr (std::is_same_v<T, bool>) {
    if (cell != "true" && cell != "false") return "true or false";
  } else if constexpr (std::is_same_v<T, std::string_view>) {
    std::string names;
    bool known = false;
    for (const auto& w : BlowoutParams::kWheelChoices) {
      known = known || cell == w.name;
      names += (names.empty() ? "" : w.value == kNoWheel ? " or " : ", ") + std::string(w.name);
    }
    if (!known) return names;
  } else {
    constexpr bool optional = std::is_same_v<T, std::optional<double>>;
    if (optional && cell.empty()) return std::nullopt;
    double x = 0;
    const auto [p, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), x);
    if (cell.empty() || ec != std::errc() || p != cell.data() + cell.size() || !std::isfinite(x))
      return optional ? "a finite number or nothing" : "a finite number";
  }
  return std::nullopt;
}

// Checks the rows of a results file whose header is `head` (case, `ncolumns` varied keys,
// the metrics, status, error, warnings) to be rows as run_case writes them: as many cells as the
// header, the case an integer >= 0, status ok or failed, the metrics of an ok case as
// metrics_cells writes them (an absent lane exit or detection empty), those of a failed
// case empty. Anything else names the file and line. (Metric columns another version wrote
// under names this one does not know are not checked.)
class RowChecker {
 public:
  RowChecker(const fs::path& csv, const std::string& head, std::size_t ncolumns)
      : csv_(csv), head_(csv_split(head)), check_(head_.size()) {
    for (std::size_t i = 1 + ncolumns; i + std::size(kTailColumns) < head_.size(); ++i)
      for_each_metric(Metrics{}, [&](const char* name, const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if (head_[i] == name) check_[i] = &metric_cell_error<T>;
      });
  }
  // The case of the row, or an InputError; on_case(k) (which may refuse the case) is
  // called once the row has its case and its fields, before its cells are checked.
  long operator()(const std::string& rec, std::uint64_t line,
                  const std::function<void(long)>& on_case) const {
    const auto fail = [&](const std::string& what) {
      throw InputError(csv_.string() + ":" + std::to_string(line) + ": " + what + kDoNotEdit);
    };
    const std::vector<std::string> cells = csv_split(rec);
    const std::string& c = cells.front();
    long k = -1;
    const auto [p, ec] = std::from_chars(c.data(), c.data() + c.size(), k);
    if (c.empty() || c.front() < '0' || c.front() > '9' || ec != std::errc() ||
        p != c.data() + c.size())
      fail("case '" + detail::shown(c) + "': expected an integer >= 0");
    if (cells.size() != head_.size())
      fail(std::to_string(cells.size()) + " fields, expected " + std::to_string(head_.size()) +
           " as in the header");
    on_case(k);
    const std::string& status = cells[cells.size() - std::size(kTailColumns)];  // the first
    if (status != "ok" && status != "failed")
      fail("status '" + detail::shown(status) + "': expected ok or failed");
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (!check_[i]) continue;
      const std::optional<std::string> expected =
          status == "failed"
              ? (cells[i].empty() ? std::nullopt
                                  : std::optional<std::string>("nothing, the case failed"))
              : check_[i](cells[i]);
      if (expected) fail(head_[i] + " '" + detail::shown(cells[i]) + "': expected " + *expected);
    }
    return k;
  }

 private:
  fs::path csv_;
  std::vector<std::string> head_;
  // A metric column's check (metric_cell_error), null for the other columns.
  std::vector<std::optional<std::string> (*)(const std::string&)> check_;
};

// Calls on_case(k) for every whole row, each checked (RowChecker).
Scan scan_results(const fs::path& csv, const std::string& head, std::size_t ncolumns,
                  const std::function<void(long)>& on_case) {
  Scan sc;
  std::ifstream in(csv, std::ios::binary);
  if (!in) throw InputError(csv.string() + ": cannot read");
  CsvReader reader(in);
  std::string rec;
  if (!reader.next(rec) || rec != head)
    throw InputError(csv.string() + ": the header does not match this sweep's columns");
  const RowChecker check(csv, head, ncolumns);
  long last = -1;
  for (;;) {
    const std::uint64_t at = reader.good_bytes();
    if (!reader.next(rec)) break;
    const long k = check(rec, reader.line(), on_case);
    if (k <= last || sc.run_starts.empty()) sc.run_starts.push_back(at);
    last = k;
    ++sc.rows;
  }
  sc.good_bytes = reader.good_bytes();
  if (sc.run_starts.empty()) sc.run_starts.push_back(sc.good_bytes);
  return sc;
}

// The rows of several runs (files and byte ranges of them), merged in case order:
// on_row(k, text, source); memory: one row a run.
struct RunSource {
  fs::path file;
  std::uint64_t begin, end;
  std::size_t source;  // the caller's index (a shard)
};

void merge_runs(const std::vector<RunSource>& runs, std::size_t ncols,
                const std::function<void(long, const std::string&, std::size_t)>& on_row) {
  struct Cursor {
    std::unique_ptr<std::ifstream> in;
    std::unique_ptr<CsvReader> reader;
    std::string rec;
    long k = -1;
    std::size_t source;
    bool advance() {
      while (reader->next(rec)) {
        k = case_of(rec);
        if (k >= 0 && csv_split(rec).size() == ncols_) return true;
      }
      return false;
    }
    std::size_t ncols_;
  };
  std::vector<Cursor> cur;
  for (const RunSource& r : runs) {
    Cursor c;
    c.in = std::make_unique<std::ifstream>(r.file, std::ios::binary);
    c.in->seekg(static_cast<std::streamoff>(r.begin));
    c.reader = std::make_unique<CsvReader>(*c.in, r.begin, r.end);
    c.source = r.source;
    c.ncols_ = ncols;
    if (c.advance()) cur.push_back(std::move(c));
  }
  while (!cur.empty()) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < cur.size(); ++i)
      if (cur[i].k < cur[best].k) best = i;
    on_row(cur[best].k, cur[best].rec, cur[best].source);
    if (!cur[best].advance()) cur.erase(cur.begin() + static_cast<std::ptrdiff_t>(best));
  }
}

// Rewrites a results file of several runs sorted by case (the first row of a case
// kept), through a temporary file and a rename.
void sort_results(const fs::path& csv, const std::string& head, const Scan& sc) {
  if (sc.run_starts.size() < 2) return;
  std::vector<RunSource> runs;
  for (std::size_t r = 0; r < sc.run_starts.size(); ++r)
    runs.push_back({csv, sc.run_starts[r],
                    r + 1 < sc.run_starts.size() ? sc.run_starts[r + 1] : sc.good_bytes, 0});
  fs::path tmp = csv;
  tmp += ".tmp." + std::to_string(::getpid());
  try {
    CsvWriter w(tmp, false);
    w.line(head, false);
    long last = -1;
    merge_runs(runs, csv_split(head).size(), [&](long k, const std::string& text, std::size_t) {
      if (k == last) return;
      last = k;
      w.line(text, false);
    });
    w.close();
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  if (::rename(tmp.c_str(), csv.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw InputError(csv.string() + ": cannot write output file: " + errno_text(e));
  }
}

// A sweep.json, its keys checked.
struct Manifest {
  json j;
  std::string hash, version, shard, header;
  std::vector<std::string> columns;  // the varied keys
  long total = 0;
};

Manifest read_manifest(const fs::path& file, const std::string& missing_hint) {
  Manifest m;
  std::ifstream in(file);
  try {
    if (!in) throw std::runtime_error("missing");
    m.j = json::parse(in);
  } catch (const std::exception&) {
    throw InputError(file.string() + ": missing or unreadable" + missing_hint);
  }
  if (!m.j.is_object())
    throw InputError(file.string() + ": expected a JSON object (a sweep's sweep.json), got " +
                     std::string(m.j.type_name()));
  auto text = [&](const char* key) {
    const auto it = m.j.find(key);
    if (it == m.j.end() || !it->is_string())
      throw InputError(file.string() + ": \"" + key + "\": expected a string, got " +
                       (it == m.j.end() ? std::string("nothing") : std::string(it->type_name())) +
                       kDoNotEdit);
    return it->get<std::string>();
  };
  m.hash = text("hash");
  m.version = text("version");
  m.shard = text("shard");
  try {
    int index = 0, count = 0;
    parse_shard(m.shard, index, count);
  } catch (const InputError&) {
    throw InputError(file.string() + ": \"shard\": expected I/N with 1 <= I <= N, got " +
                     m.j.at("shard").dump() + kDoNotEdit);
  }
  m.header = text("header");
  // The header: case, the varied keys ("columns"), the metrics (this version's, when the
  // file is of this version), status, error and warnings.
  const std::vector<std::string> head = csv_split(m.header);
  std::vector<std::string> tail;
  if (m.version == kVersion)
    for_each_metric(Metrics{}, [&tail](const char* name, const auto&) { tail.push_back(name); });
  tail.insert(tail.end(), std::begin(kTailColumns), std::end(kTailColumns));
  if (head.size() < tail.size() + 1 || head.front() != "case" ||
      !std::equal(tail.begin(), tail.end(), head.end() - static_cast<std::ptrdiff_t>(tail.size())))
    throw InputError(file.string() +
                     ": \"header\": expected case, the varied keys, the metrics, status, "
                     "error and warnings, got '" +
                     detail::shown(m.header) + "'" + kDoNotEdit);
  const auto cols = m.j.find("columns");
  if (cols == m.j.end() || !cols->is_array() ||
      !std::all_of(cols->begin(), cols->end(), [](const json& c) { return c.is_string(); }))
    throw InputError(file.string() + ": \"columns\": expected an array of strings, got " +
                     (cols == m.j.end() ? std::string("nothing") : detail::shown(cols->dump())) +
                     kDoNotEdit);
  for (const auto& c : *cols) m.columns.push_back(c.get<std::string>());
  const std::size_t most = head.size() - tail.size() - 1;  // the fields before the metrics
  if (m.columns.size() > most || (m.version == kVersion && m.columns.size() != most) ||
      !std::equal(m.columns.begin(), m.columns.end(), head.begin() + 1))
    throw InputError(file.string() + ": \"columns\": " + detail::shown(cols->dump()) +
                     " do not match \"header\" (" + detail::shown(m.header) + ")" + kDoNotEdit);
  const auto it = m.j.find("total_cases");
  if (it == m.j.end() || !it->is_number_integer() || !(it->get<double>() >= 0) ||
      it->get<double>() > static_cast<double>(kMaxSweepCases))
    throw InputError(file.string() + ": \"total_cases\": expected an integer >= 0, got " +
                     (it == m.j.end() ? std::string("nothing") : it->dump()) + kDoNotEdit);
  m.total = it->get<long>();
  return m;
}

json manifest(const Sweep& sw, const fs::path& file, int index, int count) {
  json m;
  m["sweep"] = sw.name;
  m["file"] = file.string();
  m["hash"] = sw.hash;
  m["version"] = kVersion;
  m["total_cases"] = sw.total;
  m["shard"] = std::to_string(index) + "/" + std::to_string(count);
  m["columns"] = sw.columns();
  m["header"] = header(sw);
  return m;
}

// The temporary files and directories a killed sweep left in dir and dir/cases (their
// names hold ".tmp." or ".blowout-tmp."): removed before the sweep goes on.
void remove_stale_temporaries(const fs::path& dir) {
  std::error_code ec;
  auto stale = [](const fs::path& p) {
    const std::string n = p.filename().string();
    return n.find(".blowout-tmp.") != std::string::npos || n.rfind("results.csv.tmp.", 0) == 0 ||
           n.rfind("sweep.json.tmp.", 0) == 0;
  };
  auto clean = [&](const fs::path& d, bool into_cases) {
    for (fs::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
      if (stale(it->path()))
        fs::remove_all(it->path(), ec);
      else if (into_cases && it->is_directory(ec))
        for (fs::directory_iterator c(it->path(), ec); !ec && c != end; c.increment(ec))
          if (stale(c->path())) fs::remove_all(c->path(), ec);
      ec.clear();
    }
  };
  clean(dir, false);
  if (fs::is_directory(dir / "cases", ec)) clean(dir / "cases", true);
}

std::string duration_text(double s) {
  char buf[32];
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%.0f min %02.0f s", std::floor(s / 60), std::fmod(s, 60));
  else
    std::snprintf(buf, sizeof buf, "%.0f h %02.0f min", std::floor(s / 3600),
                  std::fmod(s / 60, 60));
  return buf;
}

}  // namespace

long check_sweep(const fs::path& file) {
  return parse_sweep(file).total;
}

void parse_shard(const std::string& text, int& index, int& count) {
  const std::string usage =
      "--shard '" + text + "': expected I/N with 1 <= I <= N, e.g. --shard 2/8";
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) throw InputError(usage);
  int i = 0, n = 0;
  const auto r1 = std::from_chars(text.data(), text.data() + slash, i);
  const auto r2 = std::from_chars(text.data() + slash + 1, text.data() + text.size(), n);
  if (r1.ec != std::errc() || r1.ptr != text.data() + slash || r2.ec != std::errc() ||
      r2.ptr != text.data() + text.size() || n < 1 || i < 1 || i > n)
    throw InputError(usage);
  index = i;
  count = n;
}

std::string resume_command(const SweepOptions& opt) {
  std::string cmd = "blowout sweep " + opt.file.string() + " --out " + opt.out.string();
  if (opt.shard_count > 1)
    cmd += " --shard " + std::to_string(opt.shard_index) + "/" + std::to_string(opt.shard_count);
  if (opt.save_timeseries) cmd += " --save-timeseries";
  return cmd + " --resume";
}

SweepReport run_sweep(const SweepOptions& opt, std::ostream& progress) {
  if (opt.out.empty()) throw InputError("--out: empty path; give an output directory");
  const Sweep sw = parse_sweep(opt.file);
  SweepReport rep;
  rep.total = sw.total;
  const std::string head = header(sw);
  const long first = opt.shard_index - 1, stride = opt.shard_count;
  rep.in_shard = first < sw.total ? (sw.total - first + stride - 1) / stride : 0;
  const std::string shard = std::to_string(opt.shard_index) + "/" + std::to_string(opt.shard_count);

  // The cases of this shard done before (--resume).
  const fs::path csv = opt.out / "results.csv", man = opt.out / "sweep.json";
  std::vector<bool> done;
  std::error_code ec;
  const bool had_results = fs::exists(csv, ec);
  Scan before;
  if (had_results) {
    if (!opt.resume)
      throw InputError(
          csv.string() +
          ": results exist; pass --resume to continue that sweep, or choose another --out");
    const Manifest old =
        read_manifest(man, "; cannot tell which sweep " + csv.string() + " belongs to");
    if (old.version != kVersion)
      throw InputError(man.string() + ": written by blowout " + old.version + ", this is blowout " +
                       kVersion + "; its results would not match: choose another --out");
    if (old.hash != sw.hash)
      throw InputError(
          opt.out.string() +
          ": holds the results of a different sweep (the sweep file or its base changed)");
    if (old.shard != shard)
      throw InputError(opt.out.string() + ": holds shard " + old.shard + ", not " + shard);
    done.assign(static_cast<std::size_t>(rep.in_shard), false);
    before = scan_results(csv, head, sw.columns().size(), [&](long k) {
      if (k >= sw.total || k % stride != first)
        throw InputError(csv.string() + ": holds a row for case " + std::to_string(k) +
                         ", not a case of " +
                         (opt.shard_count > 1 ? "shard " + shard + " of " : std::string()) +
                         "this sweep (cases 0 to " + std::to_string(sw.total - 1) + ")");
      const auto i = static_cast<std::size_t>((k - first) / stride);
      if (!done[i]) ++rep.skipped;
      done[i] = true;
    });
  }

  const bool created = prepare_output_dir(opt.out);
  if (had_results) remove_stale_temporaries(opt.out);
  try {
    write_file_atomic(man, manifest(sw, opt.file, opt.shard_index, opt.shard_count)
                                   .dump(2, ' ', false, json::error_handler_t::replace) +
                               "\n");
    if (!had_results) write_file_atomic(csv, head + "\n");
  } catch (const InputError&) {
    if (created) fs::remove_all(opt.out, ec);  // nothing recorded: nothing left
    throw;
  }
  if (had_results && fs::file_size(csv, ec) != before.good_bytes) {
    // A row cut short by a kill: dropped (the case runs again).
    if (::truncate(csv.c_str(), static_cast<off_t>(before.good_bytes)) != 0) {
      const int e = errno;
      throw InputError(csv.string() + ": cannot write output file: " + errno_text(e));
    }
  }
  const fs::path cases = opt.out / "cases";
  if (opt.save_timeseries) fs::create_directories(cases, ec);

  // Rows are appended in case order as cases finish (so a kill loses nothing but the
  // rows waiting for a slower case); a resumed sweep's file is sorted at the end.
  CsvWriter out(csv, true);
  const int jobs = opt.jobs > 0 ? std::min(opt.jobs, kMaxJobs)
                                : static_cast<int>(std::clamp(std::thread::hardware_concurrency(),
                                                              1u, static_cast<unsigned>(kMaxJobs)));
  long finished = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_report = t0;
  const long skipped = rep.skipped, in_shard = rep.in_shard;
  auto report = [&](bool final) {
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - t0).count();
    const double since = std::chrono::duration<double>(now - last_report).count();
    if (!final && since < (opt.progress_bar ? 0.1 : 2.0)) return;
    last_report = now;
    const long n = skipped + finished;
    const double rate = dt > 0 ? finished / dt : 0.0;
    const double left = rate > 0 ? (in_shard - n) / rate : 0.0;
    char buf[200];
    if (opt.progress_bar) {
      const int width = 30, fill = in_shard ? static_cast<int>(width * n / in_shard) : width;
      std::snprintf(buf, sizeof buf, "\r[%s%s] %ld/%ld %5.1f%%  %.0f cases/s  %s left   ",
                    std::string(fill, '#').c_str(), std::string(width - fill, '.').c_str(), n,
                    in_shard, in_shard ? 100.0 * n / in_shard : 100.0, rate,
                    duration_text(left).c_str());
      progress << buf << (final ? "\n" : "") << std::flush;
    } else {
      // The name as `blowout run` shows it (no terminal escape codes), whole: not cut by
      // the buffer, which holds the numbers only.
      std::snprintf(buf, sizeof buf, ": %ld/%ld cases (%.0f%%), %.0f cases/s, %s left\n", n,
                    in_shard, in_shard ? 100.0 * n / in_shard : 100.0, rate,
                    duration_text(left).c_str());
      progress << "sweep " << terminal_safe(sw.name) << buf << std::flush;
    }
  };
  auto emit = [&](CaseRow&& row) {
    out.line(row.text, true);
    ++finished;
    (row.ok ? rep.ok : rep.failed)++;
    if (!row.warnings.empty()) {
      if (rep.warned++ == 0) rep.first_warning = row.warnings.front();
      if (rep.warned_cases.size() < SweepReport::kWarnedCasesNamed)
        rep.warned_cases.push_back(row.k);
    }
    report(false);
  };
  CaseSet set{first, stride, rep.in_shard, had_results ? &done : nullptr};
  RunCasesOptions ro;
  ro.jobs = jobs;
  ro.cases_dir = opt.save_timeseries ? &cases : nullptr;
  ro.stop = opt.stop;
  ro.warnings = &progress;
  try {
    run_cases(sw, set, ro, emit);
    out.close();
  } catch (const std::exception& e) {
    // An output failure (or no memory) is not a case result: the sweep stops, the cases
    // it hit are not recorded, and --resume runs them again.
    const std::string what =
        dynamic_cast<const std::bad_alloc*>(&e) ? "out of memory" : std::string(e.what());
    if (opt.progress_bar) progress << "\n";
    try {
      if (had_results)
        sort_results(csv, head, scan_results(csv, head, sw.columns().size(), [](long) {}));
    } catch (const std::exception&) {
      // Unsorted (no room to sort, perhaps): still complete for its rows; resume sorts.
    }
    throw InputError(what + "; the sweep stopped with " + std::to_string(skipped + finished) +
                     " of " + std::to_string(in_shard) +
                     " cases recorded; continue with: " + resume_command(opt));
  }
  rep.interrupted = opt.stop && opt.stop->load() && skipped + finished < in_shard;
  report(true);
  if (rep.warned > 0) {
    // One line, whatever the number of cases: how many, the first few, the first warning.
    std::string named;
    for (const long k : rep.warned_cases) named += (named.empty() ? "" : ", ") + std::to_string(k);
    if (rep.warned > static_cast<long>(rep.warned_cases.size())) named += ", ...";
    progress << "blowout: warning: sweep " << terminal_safe(sw.name) << ": " << rep.warned
             << " of the " << finished << " cases run warned (case" << (rep.warned > 1 ? "s " : " ")
             << named << "); case " << rep.warned_cases.front() << ": "
             << terminal_safe(rep.first_warning) << "; each case's warnings are in the "
             << "warnings column of " << csv.string() << "\n"
             << std::flush;
  }
  if (had_results || rep.interrupted) {
    const Scan after = scan_results(csv, head, sw.columns().size(), [](long) {});
    sort_results(csv, head, after);
  }
  return rep;
}

// Whether two paths name one directory: by their files (any spelling, a symlink), else
// (one of them missing) by their resolved names.
bool same_directory(const fs::path& a, const fs::path& b) {
  std::error_code ec, ea, eb;
  if (fs::equivalent(a, b, ec)) return true;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a, ea), ea),
                 cb = fs::weakly_canonical(fs::absolute(b, eb), eb);
  return !ea && !eb && ca == cb;
}

long merge_sweeps(const std::vector<fs::path>& shards, const fs::path& out) {
  if (shards.empty()) throw InputError("merge: no shard directories given");
  if (out.empty()) throw InputError("--out: empty path; give an output directory");
  Manifest first;
  std::set<std::string> seen_shards;
  std::vector<RunSource> runs;
  for (std::size_t s = 0; s < shards.size(); ++s) {
    const fs::path& dir = shards[s];
    if (dir.empty()) throw InputError("merge: empty path given as a shard directory");
    // The merge would replace the shard's files with the merged ones.
    if (same_directory(out, dir))
      throw InputError(out.string() + ": --out is the shard directory " + dir.string() +
                       " (the merge would overwrite it); choose an --out that is not a shard");
    const Manifest m =
        read_manifest(dir / "sweep.json", " (is " + dir.string() + " a sweep's output?)");
    if (s == 0) {
      first = m;
    } else if (m.hash != first.hash || m.header != first.header || m.total != first.total) {
      throw InputError(dir.string() + ": a shard of a different sweep than " +
                       shards.front().string());
    } else if (m.version != first.version) {
      throw InputError(dir.string() + ": written by blowout " + m.version + ", " +
                       shards.front().string() + " by blowout " + first.version +
                       "; run every shard with one version");
    }
    if (!seen_shards.insert(m.shard).second)
      throw InputError(dir.string() + ": shard " + m.shard + " given twice");
    const fs::path csv = dir / "results.csv";
    const Scan sc = scan_results(csv, first.header, first.columns.size(), [&](long k) {
      if (k >= first.total)
        throw InputError(csv.string() + ": holds a row for case " + std::to_string(k) +
                         ", not a case of this sweep (cases 0 to " +
                         std::to_string(first.total - 1) + ")");
    });
    for (std::size_t r = 0; r < sc.run_starts.size(); ++r)
      runs.push_back({csv, sc.run_starts[r],
                      r + 1 < sc.run_starts.size() ? sc.run_starts[r + 1] : sc.good_bytes, s});
  }
  // The output directory: new, or one that holds this sweep (merged before).
  std::error_code ec;
  if (fs::exists(out / "sweep.json", ec)) {
    json old;
    std::ifstream in(out / "sweep.json");
    try {
      old = json::parse(in);
    } catch (const std::exception&) {
    }
    if (!old.is_object() || !old.contains("hash") || old["hash"] != first.hash)
      throw InputError(out.string() +
                       ": holds another sweep's output (its sweep.json); choose another --out");
  } else if (fs::exists(out / "results.csv", ec)) {
    throw InputError(out.string() +
                     ": holds a results.csv without a sweep.json; choose another --out");
  }

  StagedDir staged(out);
  long rows = 0, last = -1, missing = 0;
  std::string first_missing;
  std::size_t last_source = 0;
  // Cases [a, b) are missing: counted, the first five listed.
  auto note_missing = [&](long a, long b) {
    for (long m = a; m < b; ++m) {
      if (missing >= 5) {
        missing += b - m;
        return;
      }
      first_missing += ' ';
      first_missing += std::to_string(m);
      ++missing;
    }
  };
  staged.write([&](const fs::path& dir) {
    CsvWriter w(dir / "results.csv", false);
    w.line(first.header, false);
    merge_runs(runs, csv_split(first.header).size(),
               [&](long k, const std::string& text, std::size_t source) {
                 if (k == last)
                   throw InputError(shards[source].string() + ": case " + std::to_string(k) +
                                    " is in two shards (" + shards[last_source].string() + " too)");
                 note_missing(last + 1, k);
                 last = k;
                 last_source = source;
                 ++rows;
                 w.line(text, false);
               });
    note_missing(last + 1, first.total);
    if (missing)
      throw InputError("merge: " + std::to_string(missing) + " of " + std::to_string(first.total) +
                       " cases are missing (first:" + first_missing +
                       "); run or resume the shards that hold them");
    w.close();
    json m = first.j;
    m["shard"] = "1/1";
    m["merged_from"] = json::array();
    for (const auto& d : shards) m["merged_from"].push_back(d.string());
    write_file_atomic(dir / "sweep.json",
                      m.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  });
  staged.commit();
  return rows;
}

}  // namespace blowout

namespace blowout {

std::string sweep_results_csv(const fs::path& file, int jobs, const std::atomic<bool>* stop,
                              const fs::path* relative_to, std::vector<SweepCaseRun>* runs) {
  const Sweep sw = parse_sweep(file, relative_to);
  // The CLI's runner, its rows collected in case order instead of written.
  std::string text = header(sw) + "\n";
  RunCasesOptions ro;
  ro.jobs = jobs > 0 ? std::min(jobs, kMaxJobs)
                     : static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u,
                                                   static_cast<unsigned>(kMaxJobs)));
  ro.stop = stop;
  ro.keep_runs = runs != nullptr;
  run_cases(sw, CaseSet{0, 1, sw.total, nullptr}, ro, [&](CaseRow&& row) {
    text += row.text;
    text += '\n';
    if (row.run) runs->push_back(std::move(*row.run));
  });
  return text;
}

}  // namespace blowout
