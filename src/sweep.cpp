#include "blowout/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <set>
#include <sstream>
#include <thread>
#include <type_traits>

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

// A CSV field, quoted when it needs to be (RFC 4180).
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// Splits one CSV line (no embedded newlines: error messages are one line).
std::vector<std::string> csv_split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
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
  std::string where;  // file:line:col of the entry
};

struct RandomAxis {
  std::string key;
  bool normal = false;
  double a = 0.0, b = 0.0;  // uniform [a, b], or normal (mean a, sd b)
  std::string where;
};

// A parsed, validated sweep file.
struct Sweep {
  std::string name;
  detail::TomlDoc base;  // the base scenario with the [scenario] overrides
  std::vector<GridAxis> grid;
  std::vector<RandomAxis> random;
  long samples = 1;
  std::int64_t seed = 0;
  std::string hash;  // identifies the sweep for --resume and merge
  long grid_points() const {
    long n = 1;
    for (const auto& g : grid) n *= static_cast<long>(g.values.size());
    return n;
  }
  long total() const { return grid_points() * samples; }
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
    const toml::node& v = *sw.grid[a].values.get(idx[a]);
    detail::set_value(doc, sw.grid[a].key, v,
                      sw.grid[a].where + ": [grid] " + sw.grid[a].key + " = " + detail::repr(v));
    if (cells) cells->push_back(cell(v));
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

Sweep parse_sweep(const fs::path& file) {
  const toml::table root = detail::read_toml_file(file.string(), "sweep file");
  Sweep sw;
  sw.name = file.stem().string();
  std::string identity = slurp(file);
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
    const fs::path base = file.parent_path() / n->as_string()->get();
    sw.base.root = detail::read_toml_file(base.string());
    identity += "\n--base--\n" + slurp(base);
  }
  if (const toml::node* n = root.get("scenario")) {
    if (!n->is_table()) bad(*n, "[scenario]: expected a table of scenario keys");
    apply_table(sw.base, *n->as_table(), "");
  }
  detail::scenario_from(sw.base);  // the base must be valid on its own

  // Each value of each axis must make a valid scenario with the base.
  auto try_value = [&](const std::string& key, const toml::node& v, const std::string& origin) {
    detail::TomlDoc doc = sw.base;
    detail::set_value(doc, key, v, origin);
    detail::scenario_from(doc);
  };

  if (const toml::node* n = root.get("grid")) {
    if (!n->is_table()) bad(*n, "[grid]: expected a table of \"section.key\" = values");
    for (const auto& [key, entry] : detail::scenario_entries(*n->as_table())) {
      const toml::node& node = *entry;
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
        if (!c->is_integer()) bad(*c, "[grid] \"" + ax.key + "\" count: expected an integer >= 1");
        const std::int64_t count = c->as_integer()->get();
        if (count < 1)
          bad(*c, "[grid] \"" + ax.key + "\": empty range (count = " + std::to_string(count) +
                      "; it must be >= 1)");
        if (count > 10'000'000)
          bad(*c, "[grid] \"" + ax.key + "\": count too large (at most 10000000)");
        for (std::int64_t i = 0; i < count; ++i)
          ax.values.push_back(count == 1 ? from
                                         : from + (to - from) * static_cast<double>(i) /
                                                      static_cast<double>(count - 1));
      } else {
        bad(node,
            "[grid] \"" + ax.key +
                "\": expected a list of values [a, b, ...] or a range { from = , to = , count = }");
      }
      for (const toml::node& v : ax.values)
        try_value(ax.key, v, ax.where + ": [grid] " + ax.key + " = " + detail::repr(v));
      sw.grid.push_back(std::move(ax));
    }
  }

  if (const toml::node* n = root.get("random")) {
    if (!n->is_table())
      bad(*n, "[random]: expected a table with samples, seed and \"section.key\" = distributions");
    const toml::table& t = *n->as_table();
    for (const auto& [key, item] : detail::scenario_entries(t)) {
      const toml::node& node = *item;
      if (key == "samples") {
        if (!node.is_integer() || node.as_integer()->get() < 1)
          bad(node, "[random] samples: expected an integer >= 1, got " + detail::repr(node));
        sw.samples = static_cast<long>(node.as_integer()->get());
        continue;
      }
      if (key == "seed") {
        if (!node.is_integer())
          bad(node, "[random] seed: expected an integer, got " + detail::repr(node));
        sw.seed = node.as_integer()->get();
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
      for (const auto& g : sw.grid)
        if (g.key == key)
          bad(node, "[random] \"" + key + "\": the key is already varied in [grid]");
      try_value(key, toml::value<double>(ax.a), ax.where + ": [random] " + key);
      sw.random.push_back(ax);
    }
    if (sw.random.empty() && sw.samples > 1) bad(*n, "[random]: samples given but no key to draw");
  }
  if (sw.total() > 100'000'000)
    throw InputError(file.string() + ": " + std::to_string(sw.total()) +
                     " cases: too many (at most 100000000)");
  sw.hash = fnv1a(identity);
  return sw;
}

// Appends ",field" (two appends: GCC 12 warns falsely on "," + string, PR 105329).
void add(std::string& row, const std::string& field) {
  row += ',';
  row += field;
}

std::string header(const Sweep& sw) {
  std::string h = "case";
  for (const auto& c : sw.columns()) add(h, csv_field(c));
  for_each_metric(Metrics{}, [&h](const char* name, const auto&) { add(h, name); });
  return h + ",status,error";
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
    else
      add(s, shortest(v));
  });
  return s;
}

// Rows of a results file by case index, ignoring a last line cut short by a kill.
std::map<long, std::string> read_rows(const fs::path& csv, const std::string& expected_header) {
  std::map<long, std::string> rows;
  std::ifstream in(csv);
  std::string line;
  if (!std::getline(in, line)) return rows;
  if (line != expected_header)
    throw InputError(csv.string() + ": the header does not match this sweep's columns");
  const std::size_t ncols = csv_split(expected_header).size();
  while (std::getline(in, line)) {
    if (in.eof() && !line.empty()) break;  // no newline: a row cut short
    if (csv_split(line).size() != ncols) continue;
    long k = -1;
    const auto [p, ec] = std::from_chars(line.data(), line.data() + line.size(), k);
    if (ec != std::errc() || *p != ',') continue;
    rows[k] = line;
  }
  return rows;
}

void write_sorted(const fs::path& csv, const std::string& head,
                  const std::map<long, std::string>& rows) {
  std::string text = head + "\n";
  for (const auto& [k, row] : rows) text += row + "\n";
  write_file_atomic(csv, text);
}

json manifest(const Sweep& sw, const fs::path& file, int index, int count) {
  json m;
  m["sweep"] = sw.name;
  m["file"] = file.string();
  m["hash"] = sw.hash;
  m["version"] = kVersion;
  m["total_cases"] = sw.total();
  m["shard"] = std::to_string(index) + "/" + std::to_string(count);
  m["columns"] = sw.columns();
  m["header"] = header(sw);
  return m;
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
  return parse_sweep(file).total();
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

SweepReport run_sweep(const SweepOptions& opt, std::ostream& progress) {
  const Sweep sw = parse_sweep(opt.file);
  SweepReport rep;
  rep.total = sw.total();
  const std::string head = header(sw);

  // The cases of this shard, less those done before (--resume).
  const fs::path csv = opt.out / "results.csv", man = opt.out / "sweep.json";
  std::map<long, std::string> done;
  if (fs::exists(csv)) {
    if (!opt.resume)
      throw InputError(
          csv.string() +
          ": results exist; pass --resume to continue that sweep, or choose another --out");
    std::ifstream mi(man);
    json old;
    try {
      old = json::parse(mi);
    } catch (const std::exception&) {
      throw InputError(man.string() + ": missing or unreadable; cannot tell which sweep " +
                       csv.string() + " belongs to");
    }
    if (old.value("hash", "") != sw.hash)
      throw InputError(
          opt.out.string() +
          ": holds the results of a different sweep (the sweep file or its base changed)");
    if (old.value("shard", "") !=
        std::to_string(opt.shard_index) + "/" + std::to_string(opt.shard_count))
      throw InputError(opt.out.string() + ": holds shard " + old.value("shard", "?") + ", not " +
                       std::to_string(opt.shard_index) + "/" + std::to_string(opt.shard_count));
    done = read_rows(csv, head);
  }
  std::vector<long> todo;
  for (long k = opt.shard_index - 1; k < rep.total; k += opt.shard_count) {
    ++rep.in_shard;
    if (done.count(k))
      ++rep.skipped;
    else
      todo.push_back(k);
  }

  prepare_output_dir(opt.out);
  write_file_atomic(man, manifest(sw, opt.file, opt.shard_index, opt.shard_count).dump(2) + "\n");
  // Rows are appended as cases finish (so a kill loses nothing finished), then sorted.
  write_sorted(csv, head, done);
  std::ofstream out(csv, std::ios::app);
  if (!out) throw InputError(csv.string() + ": cannot write");

  const int jobs = opt.jobs > 0 ? opt.jobs : std::max(1u, std::thread::hardware_concurrency());
  std::atomic<std::size_t> next{0};
  std::mutex io;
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
      std::snprintf(buf, sizeof buf, "sweep %s: %ld/%ld cases (%.0f%%), %.0f cases/s, %s left\n",
                    sw.name.c_str(), n, in_shard, in_shard ? 100.0 * n / in_shard : 100.0, rate,
                    duration_text(left).c_str());
      progress << buf << std::flush;
    }
  };

  const std::size_t n_columns = sw.columns().size();
  auto worker = [&] {
    for (std::size_t i; (i = next++) < todo.size();) {
      const long k = todo[i];
      std::vector<std::string> cells;
      std::string row = std::to_string(k);
      bool ok = false;
      std::string error, metrics;
      try {
        const detail::TomlDoc doc = case_doc(sw, k, &cells);
        Scenario s = detail::scenario_from(doc);
        s.name = sw.name + "#" + std::to_string(k);
        const RunResult r = simulate(s, {.record = opt.save_timeseries});
        metrics = metrics_cells(r.metrics);
        if (opt.save_timeseries) {
          const fs::path dir = opt.out / "cases" / std::to_string(k);
          fs::create_directories(dir);
          write_run_outputs(dir, s, r);
        }
        ok = true;
      } catch (const std::exception& e) {
        error = e.what();
        metrics = std::string(metric_count(), ',');
      }
      for (const auto& c : cells) add(row, csv_field(c));
      // A case that failed before its values were drawn still gets its columns.
      for (std::size_t c = cells.size(); c < n_columns; ++c) row += ",";
      row += metrics;
      row += ok ? ",ok," : ",failed,";
      row += csv_field(error);
      const std::lock_guard lock(io);
      out << row << '\n' << std::flush;
      done[k] = row;
      ++finished;
      (ok ? rep.ok : rep.failed)++;
      report(false);
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < std::min<int>(jobs, static_cast<int>(todo.size())); ++j)
    pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  report(true);
  out.close();
  write_sorted(csv, head, done);
  return rep;
}

long merge_sweeps(const std::vector<fs::path>& shards, const fs::path& out) {
  if (shards.empty()) throw InputError("merge: no shard directories given");
  std::string hash, head;
  long total = -1;
  std::map<long, std::string> rows;
  std::set<std::string> seen_shards;
  json first;
  for (const auto& dir : shards) {
    std::ifstream mi(dir / "sweep.json");
    json m;
    try {
      m = json::parse(mi);
    } catch (const std::exception&) {
      throw InputError((dir / "sweep.json").string() + ": missing or unreadable (is " +
                       dir.string() + " a sweep's output?)");
    }
    if (hash.empty()) {
      hash = m.value("hash", "");
      head = m.value("header", "");
      total = m.value("total_cases", -1L);
      first = m;
    } else if (m.value("hash", "") != hash) {
      throw InputError(dir.string() + ": a shard of a different sweep than " +
                       shards.front().string());
    }
    if (!seen_shards.insert(m.value("shard", "")).second)
      throw InputError(dir.string() + ": shard " + m.value("shard", "") + " given twice");
    for (auto& [k, row] : read_rows(dir / "results.csv", head))
      if (!rows.emplace(k, row).second)
        throw InputError(dir.string() + ": case " + std::to_string(k) + " is in two shards");
  }
  std::vector<long> missing;
  for (long k = 0; k < total; ++k)
    if (!rows.count(k)) missing.push_back(k);
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < std::min<std::size_t>(missing.size(), 5); ++i) {
      list += ' ';
      list += std::to_string(missing[i]);
    }
    throw InputError("merge: " + std::to_string(missing.size()) + " of " + std::to_string(total) +
                     " cases are missing (first:" + list +
                     "); run or resume the shards that hold them");
  }
  prepare_output_dir(out);
  first["shard"] = "1/1";
  first["merged_from"] = json::array();
  for (const auto& d : shards) first["merged_from"].push_back(d.string());
  write_file_atomic(out / "sweep.json", first.dump(2) + "\n");
  write_sorted(out / "results.csv", head, rows);
  return static_cast<long>(rows.size());
}

}  // namespace blowout
