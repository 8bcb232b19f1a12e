// Reading a finished sweep back: sweep.csv by column name, summary.json, and the check that
// both describe the same grid.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "auvdx/core/controller.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/output_set.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/studies/sweep_report.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<std::string> parse_csv_line(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        cur += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      f.push_back(std::move(cur));
      cur.clear();
    } else {
      cur += ch;
    }
  }
  f.push_back(std::move(cur));
  return f;
}

/// A non-negative decimal integer of at most 18 digits; nullopt otherwise.
std::optional<std::size_t> parse_index(const std::string& s) {
  if (s.empty() || s.size() > 18) return std::nullopt;
  std::size_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + static_cast<std::size_t>(c - '0');
  }
  return v;
}

std::string read_regular(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError(path, "", "is not a regular file; allowed: the file 'auvdx sweep' wrote");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The study whose results DIR holds ("montecarlo", "sweep", …): its store's study, else the
/// command its manifest names; "" when neither says.
std::string study_in(const std::string& dir) {
  std::error_code ec;
  if (fs::is_regular_file(store_path(dir), ec)) {
    try {
      return printable(read_store_metadata(store_path(dir)).study, 40);
    } catch (const std::exception&) {
      // Not a store auvdx can read: the manifest may still say.
    }
  }
  try {
    const json m = json::parse(read_regular(dir + "/manifest.json"));
    std::string cmd = m.at("command").get<std::string>();
    if (cmd.rfind("auvdx ", 0) == 0) cmd.erase(0, 6);
    return cmd.find_first_of(" \n") == std::string::npos ? printable(cmd, 40) : "";
  } catch (const std::exception&) {
    return "";
  }
}

std::string line_key(std::size_t lineno) {
  return "line " + std::to_string(lineno);
}

}  // namespace

std::size_t SweepCsv::column(const std::string& name, const std::string& file) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) throw InputError(file, name, "missing column");
  return static_cast<std::size_t>(it - columns.begin());
}

SweepCsv parse_sweep_csv(const std::string& text, const std::string& name) {
  SweepCsv csv;
  std::size_t start = 0, lineno = 0;
  while (start < text.size()) {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos) nl = text.size();
    std::string line = text.substr(start, nl - start);
    start = nl + 1;
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> f = parse_csv_line(line);
    if (lineno == 1) {
      csv.columns = std::move(f);
      continue;
    }
    if (f.size() != csv.columns.size()) {
      throw InputError(name, line_key(lineno),
                       "has " + std::to_string(f.size()) + " fields; allowed: " +
                           std::to_string(csv.columns.size()) + " (one per header column)");
    }
    csv.rows.push_back(std::move(f));
  }
  if (csv.columns.empty()) throw InputError(name, "header", "empty file; allowed: a sweep.csv");
  const std::set<std::string> unique(csv.columns.begin(), csv.columns.end());
  if (unique.size() != csv.columns.size())
    throw InputError(name, "header", "a column name appears twice; allowed: unique names");
  const std::size_t c_point = csv.column("point", name), c_status = csv.column("status", name);
  csv.column("controller", name);
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    if (!parse_index(csv.rows[r][c_point]))
      throw InputError(name, line_key(r + 2), "point is not an integer ≥ 0");
    parse_run_status(csv.rows[r][c_status], name);
  }
  return csv;
}

namespace {
constexpr double kMaxAxisValue = 1e300;

/// A sweep summary's requirements: "requirements" (a list of INDEX<=VALUE texts), or the one
/// "threshold" {index, value} (INDEX ≤ VALUE) of summaries older than requirements.
Requirements summary_requirements(const json& sum, const std::string& name) {
  if (!sum.contains("requirements")) {
    const json& th = sum.at("threshold");
    Requirement r{resolve_index(th.at("index").get<std::string>(), name), Comparison::kAtMost,
                  th.at("value").get<double>()};
    if (!std::isfinite(r.value))
      throw std::runtime_error("threshold value: allowed: a finite number");
    return Requirements{{r}};
  }
  std::vector<std::string> texts;
  for (const json& r : sum.at("requirements")) texts.push_back(r.get<std::string>());
  return parse_requirements(texts, name, "requirements");
}

/// summary.json of a sweep ("auvdx-sweep-1", with its threshold) or of a derivative grid
/// ("auvdx-derivatives-1", none).
void parse_summary(const std::string& text, const std::string& name, SweepTable& t,
                   const std::string& format) {
  try {
    const json sum = json::parse(text);
    if (sum.at("format").get<std::string>() != format) throw std::runtime_error("format");
    for (const auto& a : sum.at("axes")) {
      t.axis_names.push_back(a.at("name").get<std::string>());
      t.axis_units.push_back(a.at("unit").get<std::string>());
      t.axis_values.push_back(a.at("values").get<std::vector<double>>());
      if (t.axis_values.back().empty()) throw std::runtime_error("an axis without values");
      // The figures draw axis values and the cells around them (v ± half a step): finite
      // and far from overflow, as every grid auvdx writes.
      for (double v : t.axis_values.back())
        if (!(std::abs(v) <= kMaxAxisValue))
          throw std::runtime_error("axis " + printable(t.axis_names.back()) +
                                   ": a value beyond ±1e300; allowed: finite values");
    }
    if (t.axis_names.empty()) throw std::runtime_error("no axes");
    if (format == "auvdx-sweep-1") t.requirements = summary_requirements(sum, name);
    if (sum.contains("actuator_limits")) {
      const json& l = sum.at("actuator_limits");
      t.limits.known = true;
      t.limits.enforced = l.at("enforced").get<bool>();
      t.limits.tau_u_N = l.at("tau_u_N").get<double>();
      t.limits.tau_q_N_m = l.at("tau_q_N_m").get<double>();
      t.limits.tau_r_N_m = l.at("tau_r_N_m").get<double>();
      t.limits.vehicle = l.at("vehicle").get<std::string>();
      t.limits.swept = l.at("swept").get<std::vector<std::string>>();
    }
  } catch (const std::exception& e) {
    throw InputError(name, "",
                     std::string(format == "auvdx-sweep-1" ? "not a sweep summary ("
                                                           : "not a derivative-grid summary (") +
                         e.what() + ")");
  }
}
}  // namespace

void parse_sweep_summary(const std::string& text, const std::string& name, SweepTable& t) {
  parse_summary(text, name, t, "auvdx-sweep-1");
}

namespace {

/// Places the rows of `csv` on the grid of `t` (controllers in order of appearance), checking
/// one row per point and controller and each row's axis values against the summary.
void place_rows(SweepTable& t, SweepCsv&& csv, const std::string& path) {
  const std::size_t c_point = csv.column("point", path), c_ctrl = csv.column("controller", path);
  const std::size_t c_status = csv.column("status", path);
  std::vector<std::size_t> c_axis;
  for (const std::string& a : t.axis_names) c_axis.push_back(csv.column(a, path));
  std::map<std::string, std::size_t> ctrl_pos;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const std::string& name = csv.rows[r][c_ctrl];
    // A controller names files and figures: only the names auvdx writes.
    const std::vector<std::string> known = kControllerNames.names();
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw InputError(path, "controller",
                       line_key(r + 2) + ": '" + printable(name) +
                           "' is not a controller; allowed: " + join(known));
    if (ctrl_pos.emplace(name, ctrl_pos.size()).second) t.controllers.push_back(name);
  }
  const std::size_t np = grid_size(t.dims()), nc = t.controllers.size();
  if (nc == 0 || csv.rows.size() / nc != np || csv.rows.size() % nc != 0)
    throw InputError(path, "rows",
                     std::to_string(csv.rows.size()) + " rows; allowed: one per " +
                         "point of summary.json and controller");
  t.status.assign(nc, std::vector<RunStatus>(np, RunStatus::kInfeasible));
  t.cells.assign(nc, std::vector<std::vector<std::string>>(np));
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    std::vector<std::string>& f = csv.rows[r];
    const std::size_t p = static_cast<std::size_t>(std::strtoull(f[c_point].c_str(), nullptr, 10));
    const std::size_t c = ctrl_pos.at(f[c_ctrl]);
    if (p >= np || !t.cells[c][p].empty())
      throw InputError(path, "line " + std::to_string(r + 2), "point outside the grid or repeated");
    const std::vector<std::size_t> co = point_coords(t.dims(), p);
    for (std::size_t k = 0; k < c_axis.size(); ++k) {
      if (std::strtod(f[c_axis[k]].c_str(), nullptr) != t.axis_values[k][co[k]])
        throw InputError(path, t.axis_names[k],
                         "line " + std::to_string(r + 2) + ": value does not match summary.json");
    }
    t.status[c][p] = parse_run_status(f[c_status], path);
    t.cells[c][p] = std::move(f);
  }
  t.columns = std::move(csv.columns);
}

}  // namespace

std::vector<std::size_t> SweepTable::dims() const {
  std::vector<std::size_t> d;
  for (const auto& v : axis_values) d.push_back(v.size());
  return d;
}

std::size_t SweepTable::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end() || name == "point" || name == "controller" || name == "status" ||
      name == "reason") {
    throw InputError("--index", name,
                     "not a column of " + dir + "/sweep.csv; allowed: " + join(Indices::names()));
  }
  return static_cast<std::size_t>(it - columns.begin());
}

double SweepTable::value(std::size_t c, std::size_t p, std::size_t col) const {
  const std::string& s = cells[c][p][col];
  if (s.empty()) return NAN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() ? v : NAN;
}

SweepTable read_sweep(const std::string& dir) {
  require_clean_journal(dir, "", "auvdx sweep");
  const std::string sum_path = dir + "/summary.json", csv_path = dir + "/sweep.csv";
  std::error_code ec;
  if (!fs::exists(sum_path, ec) || !fs::exists(csv_path, ec)) {
    const std::string study = study_in(dir);
    if (!study.empty() && study != "sweep")
      throw InputError(dir, "sweep.csv",
                       "holds the results of a " + study + " study ('auvdx " + study +
                           "'), not a sweep; allowed: the output directory of 'auvdx sweep "
                           "--out DIR'");
    // A started sweep has its store (or, before the store, a checkpoint) but no outputs yet.
    const bool started =
        fs::exists(store_path(dir), ec) || fs::exists(dir + "/checkpoint.jsonl", ec);
    throw InputError(dir, "sweep.csv",
                     started ? "the sweep in this directory is not finished; run the same "
                               "'auvdx sweep' command again to resume it"
                             : "no sweep results here (expected summary.json and sweep.csv "
                               "written by 'auvdx sweep --out DIR')");
  }
  return parse_sweep(read_regular(sum_path), read_regular(csv_path), dir);
}

SweepTable parse_sweep(const std::string& summary_text, const std::string& csv_text,
                       const std::string& dir) {
  SweepTable t;
  t.dir = dir;
  const std::string sum_path = dir + "/summary.json", csv_path = dir + "/sweep.csv";
  parse_sweep_summary(summary_text, sum_path, t);
  place_rows(t, parse_sweep_csv(csv_text, csv_path), csv_path);
  return t;
}

SweepTable parse_derivative_grid(const std::string& summary_text, const std::string& csv_text,
                                 const std::string& dir) {
  SweepTable t;
  t.dir = dir;
  const std::string sum_path = dir + "/summary.json", csv_path = dir + "/derivatives.csv";
  parse_summary(summary_text, sum_path, t, "auvdx-derivatives-1");
  if (t.axis_names != std::vector<std::string>{"x_g", "z_g"})
    throw InputError(sum_path, "axes", "allowed: the axes x_g, z_g of a derivative grid");
  place_rows(t, parse_sweep_csv(csv_text, csv_path), csv_path);
  const std::vector<std::string> derivs = derivative_columns(t), names = Indices::names();
  if (derivs.empty())
    throw InputError(csv_path, "header", "no derivative column (d_INDEX_d_x_g, d_INDEX_d_z_g)");
  for (const std::string& c : derivs) {
    // The index names figure files and labels: only the indices auvdx computes.
    if (std::find(names.begin(), names.end(), c.substr(2, c.size() - 8)) == names.end())
      throw InputError(csv_path, "header",
                       "column '" + printable(c) +
                           "': allowed: d_INDEX_d_x_g, d_INDEX_d_z_g with "
                           "INDEX one of " +
                           join(names));
  }
  return t;
}

SweepTable read_derivative_grid(const std::string& dir) {
  require_clean_journal(dir, "", "auvdx sensitivity");
  const std::string sum_path = dir + "/summary.json", csv_path = dir + "/derivatives.csv";
  std::error_code ec;
  if (!fs::exists(sum_path, ec) || !fs::exists(csv_path, ec))
    throw InputError(dir, "derivatives.csv",
                     "no derivative grid here (expected summary.json and derivatives.csv "
                     "written by 'auvdx sensitivity --method local --grid … --out DIR')");
  return parse_derivative_grid(read_regular(sum_path), read_regular(csv_path), dir);
}

std::vector<std::string> derivative_columns(const SweepTable& d) {
  std::vector<std::string> out;
  for (const std::string& c : d.columns) {
    const bool x = c.size() > 8 && c.rfind("d_", 0) == 0 && c.substr(c.size() - 6) == "_d_x_g";
    const bool z = c.size() > 8 && c.rfind("d_", 0) == 0 && c.substr(c.size() - 6) == "_d_z_g";
    if (x || z) out.push_back(c);
  }
  return out;
}

void check_derivatives_match(const SweepTable& sweep, const SweepTable& deriv,
                             const std::string& flag) {
  for (std::size_t a = 0; a < 2; ++a) {
    const std::string& name = deriv.axis_names[a];
    const auto it = std::find(sweep.axis_names.begin(), sweep.axis_names.end(), name);
    if (it == sweep.axis_names.end())
      throw InputError(flag, name, "the sweep in " + sweep.dir + " has no " + name + " axis");
    const std::vector<double>& sv = sweep.axis_values[it - sweep.axis_names.begin()];
    const std::vector<double>& dv = deriv.axis_values[a];
    bool same = sv.size() == dv.size();
    for (std::size_t i = 0; same && i < sv.size(); ++i)
      same = std::abs(sv[i] - dv[i]) <= 1e-12 * std::max(1.0, std::abs(sv[i]));
    if (!same)
      throw InputError(flag, name,
                       "the derivative grid has " + std::to_string(dv.size()) + " values of " +
                           name + " from " + fmt_value(dv.front()) + " to " + fmt_value(dv.back()) +
                           ", the sweep " + std::to_string(sv.size()) + " from " +
                           fmt_value(sv.front()) + " to " + fmt_value(sv.back()) +
                           "; allowed: the sweep's grid (run sensitivity with --grid " + name +
                           "=" + fmt_value(sv.front()) + ":" + fmt_value(sv.back()) + ":" +
                           std::to_string(sv.size()) + ")");
  }
  for (std::size_t k = 0; k < sweep.axis_names.size(); ++k) {
    if (sweep.axis_names[k] != "x_g" && sweep.axis_names[k] != "z_g" &&
        sweep.axis_values[k].size() > 1)
      throw InputError(flag, sweep.axis_names[k],
                       "the sweep also varies " + sweep.axis_names[k] +
                           "; allowed: derivative maps beside a sweep over x_g and z_g only");
  }
  std::vector<std::string> a = sweep.controllers, b = deriv.controllers;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  if (a != b)
    throw InputError(flag, "controllers",
                     "the derivative grid has controllers " + join(deriv.controllers) +
                         ", the sweep " + join(sweep.controllers) +
                         "; allowed: the same controllers (--controllers " +
                         join(sweep.controllers, ",") + ")");
}

}  // namespace auvdx::studies
