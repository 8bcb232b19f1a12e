// Reading a finished study back as a typed table: the rows are the store's records (decoded by
// the study's codec), the grid and controllers its fingerprint's; summary.json adds the axes'
// units and the actuator limits, and must describe the same grid.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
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

/// The command whose output set DIR holds, by its manifest ("montecarlo", …); "" when it
/// does not say.
std::string manifest_study(const std::string& dir) {
  try {
    const json m = json::parse(read_regular(dir + "/manifest.json"));
    std::string cmd = m.at("command").get<std::string>();
    if (cmd.rfind("auvdx ", 0) == 0) cmd.erase(0, 6);
    return cmd.find_first_of(" \n") == std::string::npos ? printable(cmd, 40) : "";
  } catch (const std::exception&) {
    return "";
  }
}

constexpr double kMaxAxisValue = 1e300;

/// The requirements of a sweep's summary.json or fingerprint: "requirements" (a list of
/// INDEX<=VALUE texts), or the one "threshold" {index, value} (INDEX ≤ VALUE) of sweeps older
/// than requirements.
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

/// A list of sentences of a sweep's summary.json (none when absent), each shown as text (a
/// study directory is data: printable, at most 64 of at most 2000 bytes).
std::vector<std::string> summary_texts(const json& sum, const char* key) {
  std::vector<std::string> out;
  if (!sum.contains(key)) return out;
  const json& a = sum.at(key);
  if (!a.is_array() || a.size() > 64)
    throw std::runtime_error(std::string(key) + ": allowed: a list of at most 64 sentences");
  for (const json& s : a) out.push_back(printable(s.get<std::string>(), 2000));
  return out;
}

/// summary.json of a sweep ("auvdx-sweep-1", with its requirements) or of a derivative grid
/// ("auvdx-derivatives-1", none): axes, units, values, requirements and actuator limits.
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
    if (format == "auvdx-sweep-1") {
      t.requirements = summary_requirements(sum, name);
      t.answer = summary_texts(sum, "answer");
      t.warnings = summary_texts(sum, "warnings");
    }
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

/// The controllers of a store's fingerprint (and a derivative grid's indices into `indices`),
/// once it is checked to be a sweep's (a derivative grid's: its axes under "grid", its runs'
/// settings under "runs") with the axes and requirements of summary.json, read into `t`.
/// InputError naming the store or summary.json otherwise; controller and index names only
/// auvdx's (they name files and figures).
std::vector<std::string> stored_controllers(const json& fp, const SweepTable& t,
                                            const std::string& path, const std::string& sum_path,
                                            std::vector<std::string>* indices) {
  const bool deriv = indices != nullptr;
  std::vector<std::string> ctrl;
  json axes = json::array(), grid;
  Requirements stored;
  try {
    const json& runs = deriv ? fp.at("runs") : fp;
    if (runs.at("format") != "auvdx-sweep-2" || (deriv && fp.at("method") != "local"))
      throw std::runtime_error("format");
    ctrl = runs.at("controller_order").get<std::vector<std::string>>();
    if (deriv) *indices = fp.at("indices").get<std::vector<std::string>>();
    grid = fp.at(deriv ? "grid" : "axes");
    if (!deriv) stored = summary_requirements(fp, path);
  } catch (const std::exception& e) {
    throw InputError(path, "fingerprint",
                     std::string("not the fingerprint of ") +
                         (deriv ? "a derivative grid" : "a sweep") + " (" + e.what() +
                         "); allowed: a store written by auvdx");
  }
  for (std::size_t k = 0; k < t.axis_names.size(); ++k)
    axes.push_back({{"name", t.axis_names[k]}, {"values", t.axis_values[k]}});
  const std::string beside =
      "store.sqlite beside it; allowed: the summary.json auvdx wrote with it";
  if (grid != axes) throw InputError(sum_path, "axes", "do not match the grid of " + beside);
  if (!deriv && stored.all != t.requirements.all)
    throw InputError(sum_path, "requirements", "do not match the sweep's in " + beside);
  const std::vector<std::string> known = kControllerNames.names(), names = Indices::names();
  for (std::size_t c = 0; c < ctrl.size(); ++c)
    if (std::find(known.begin(), known.end(), ctrl[c]) == known.end() ||
        std::find(ctrl.begin(), ctrl.begin() + c, ctrl[c]) != ctrl.begin() + c)
      throw InputError(path, "controller",
                       "'" + printable(ctrl[c]) +
                           "' is not a controller or appears twice; allowed: " + join(known));
  if (ctrl.empty()) throw InputError(path, "controller", "none; allowed: " + join(known));
  for (const std::string& ix : deriv ? *indices : std::vector<std::string>{})
    if (std::find(names.begin(), names.end(), ix) == names.end())
      throw InputError(path, "indices",
                       "'" + printable(ix) + "' is not an index; allowed: " + join(names));
  return ctrl;
}

/// Every record of a finished study on a grid of `rows` rows, decoded by point: InputError
/// naming the store when its metadata say another study or a shard, a record is missing (the
/// study is not finished), outside the grid, refused by its checksum or not decodable.
template <class Decode>
auto finished_rows(const StoreMetadata& md, const std::vector<StoredRecord>& records,
                   std::size_t rows, const std::string& path, const std::string& command,
                   Decode decode) {
  const bool fits = rows > 0 && md.points == rows && records.size() == rows;
  if (!fits && records.size() < md.points)
    throw InputError(path, "points",
                     std::to_string(records.size()) + " of " + std::to_string(md.points) +
                         " stored: the study in this directory is not finished; run the same '" +
                         command + "' command again to resume it");
  if (!fits)
    throw InputError(path, "points",
                     std::to_string(md.points) + " points recorded, " + std::to_string(rows) +
                         " on the grid of its fingerprint; allowed: a store written by auvdx");
  std::vector<decltype(decode(std::string()))> out;
  out.reserve(rows);
  for (std::size_t i = 0; i < records.size(); ++i) {
    const StoredRecord& r = records[i];
    const std::string key = "point " + std::to_string(r.point);
    if (r.point != i)
      throw InputError(path, key,
                       "outside the grid or repeated; allowed: a store written by auvdx");
    if (!r.intact)
      throw InputError(path, key,
                       "its record does not match its checksum (edited, or copied from another "
                       "point or study); allowed: the records auvdx wrote (the same '" +
                           command + "' command computes such a point again)");
    try {
      out.push_back(decode(r.record));
    } catch (const InputError& e) {
      throw InputError(path, key,
                       "its record cannot be read (" + e.key() + ": " + e.problem() +
                           "); allowed: the records auvdx writes (the same '" + command +
                           "' command computes such a point again)");
    }
  }
  return out;
}

/// Refuses the store of another study or a shard (a shard holds only its share).
void check_study(const StoreMetadata& md, const std::string& path, const std::string& study) {
  if (md.study != study)
    throw InputError(path, "study",
                     "holds the results of a " + printable(md.study, 40) + " study, not " +
                         (study == "sweep" ? "a sweep" : "a derivative grid") +
                         "; allowed: the output directory of 'auvdx " + study + " --out DIR'");
  if (md.shard.active())
    throw InputError(path, "shard",
                     "holds shard " + md.shard.text() +
                         " of a study, which writes no outputs; allowed: a whole study (combine "
                         "the shards with auvdx merge --out DIR SHARD_DIR...)");
}

/// Rows of a grid of `np` points and `nc` controllers; 0 when the product overflows.
std::size_t grid_rows(std::size_t np, std::size_t nc) {
  return np == SIZE_MAX || nc == 0 || np > SIZE_MAX / nc ? 0 : np * nc;
}

/// Places row p · nc + c of `rows` (status, values) at (c, p) of `t`.
template <class Row, class Values>
void place_rows(SweepTable& t, const std::vector<Row>& rows, Values values) {
  const std::size_t nc = t.controllers.size(), np = nc ? rows.size() / nc : 0;
  t.status.assign(nc, std::vector<RunStatus>(np));
  t.values.assign(nc, std::vector<std::vector<double>>(np));
  for (std::size_t row = 0; row < rows.size(); ++row) {
    t.status[row % nc][row / nc] = rows[row].status;
    t.values[row % nc][row / nc] = values(rows[row]);
  }
}

}  // namespace

std::vector<std::size_t> SweepTable::dims() const {
  std::vector<std::size_t> d;
  for (const auto& v : axis_values) d.push_back(v.size());
  return d;
}

std::size_t SweepTable::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end())
    throw InputError("--index", name,
                     "not a column of " + dir + "/sweep.csv; allowed: " + join(Indices::names()));
  return static_cast<std::size_t>(it - columns.begin());
}

double SweepTable::value(std::size_t c, std::size_t p, std::size_t col) const {
  const std::vector<double>& v = values[c][p];
  return col < v.size() ? v[col] : NAN;
}

SweepTable sweep_table(const std::string& summary_text, const StoreMetadata& store,
                       const std::vector<StoredRecord>& records, const std::string& dir) {
  const std::string path = store_path(dir), sum_path = dir + "/summary.json";
  check_study(store, path, "sweep");
  SweepTable t;
  t.dir = dir;
  parse_summary(summary_text, sum_path, t, "auvdx-sweep-1");
  t.controllers = stored_controllers(store.fingerprint, t, path, sum_path, nullptr);
  t.columns = Indices::names();
  const std::size_t rows = grid_rows(grid_size(t.dims()), t.controllers.size());
  place_rows(t, finished_rows(store, records, rows, path, "auvdx sweep", decode_outcome),
             [](const RunOutcome& r) { return r.indices; });
  return t;
}

SweepTable read_sweep(const std::string& dir) {
  require_clean_journal(dir, "", "auvdx sweep");
  const std::string sum_path = dir + "/summary.json", csv_path = dir + "/sweep.csv";
  std::error_code ec;
  const bool has_store = fs::exists(fs::symlink_status(store_path(dir), ec));
  if (!fs::exists(sum_path, ec) || !fs::exists(csv_path, ec) || !has_store) {
    if (has_store) {  // another study's store, or a shard: say so, not "unfinished"
      std::optional<StoreMetadata> md;
      try {
        md = read_store_metadata(store_path(dir));
      } catch (const std::exception&) {
        // Not a store auvdx can read: what is missing is said below.
      }
      if (md) check_study(*md, store_path(dir), "sweep");
    }
    const std::string study = manifest_study(dir);
    if (!study.empty() && study != "sweep")
      throw InputError(dir, "sweep.csv",
                       "holds the results of a " + study + " study ('auvdx " + study +
                           "'), not a sweep; allowed: the output directory of 'auvdx sweep "
                           "--out DIR'");
    if (!has_store && fs::exists(csv_path, ec))
      throw InputError(dir, "store.sqlite",
                       "no results store beside sweep.csv (a sweep of an earlier auvdx, or the "
                       "store was removed); the report reads the runs from store.sqlite; "
                       "allowed: the output directory of 'auvdx sweep --out DIR' (run the sweep "
                       "again)");
    // A started sweep has its store (or, before the store, a checkpoint) but no outputs yet.
    const bool started = has_store || fs::exists(dir + "/checkpoint.jsonl", ec);
    throw InputError(dir, "sweep.csv",
                     started ? "the sweep in this directory is not finished; run the same "
                               "'auvdx sweep' command again to resume it"
                             : "no sweep results here (expected summary.json and sweep.csv "
                               "written by 'auvdx sweep --out DIR')");
  }
  std::vector<StoredRecord> records;
  const StoreMetadata md = read_store(store_path(dir), records);
  return sweep_table(read_regular(sum_path), md, records, dir);
}

SweepTable derivative_table(const std::vector<std::vector<double>>& xz_values,
                            const std::vector<std::string>& controllers,
                            const std::vector<std::string>& indices, const SweepLimits& limits,
                            const std::vector<DerivativePoint>& grid, const std::string& dir) {
  SweepTable t;
  t.dir = dir;
  t.axis_names = {"x_g", "z_g"};
  t.axis_units = {"m", "m"};
  t.axis_values = xz_values;
  t.controllers = controllers;
  t.limits = limits;
  AUVDX_ASSERT(xz_values.size() == 2 && grid.size() == grid_size(t.dims()) * controllers.size(),
               "derivative_table: one point per grid point and controller");
  for (const std::string& ix : indices)
    t.columns.insert(t.columns.end(), {ix, "d_" + ix + "_d_x_g", "d_" + ix + "_d_z_g"});
  place_rows(t, grid, [](const DerivativePoint& g) { return g.values; });
  return t;
}

SweepTable read_derivative_grid(const std::string& dir) {
  require_clean_journal(dir, "", "auvdx sensitivity");
  const std::string sum_path = dir + "/summary.json", csv_path = dir + "/derivatives.csv";
  const std::string path = store_path(dir);
  std::error_code ec;
  if (!fs::exists(sum_path, ec) || !fs::exists(csv_path, ec) ||
      !fs::exists(fs::symlink_status(path, ec)))
    throw InputError(dir, "derivatives.csv",
                     "no derivative grid here (expected summary.json, derivatives.csv and "
                     "store.sqlite written by 'auvdx sensitivity --method local --grid … --out "
                     "DIR')");
  std::vector<StoredRecord> records;
  const StoreMetadata md = read_store(path, records);
  check_study(md, path, "sensitivity");
  SweepTable s;
  parse_summary(read_regular(sum_path), sum_path, s, "auvdx-derivatives-1");
  if (s.axis_names != std::vector<std::string>{"x_g", "z_g"})
    throw InputError(sum_path, "axes", "allowed: the axes x_g, z_g of a derivative grid");
  std::vector<std::string> indices;
  const std::vector<std::string> ctrl =
      stored_controllers(md.fingerprint, s, path, sum_path, &indices);
  const std::size_t rows = grid_rows(grid_size(s.dims()), ctrl.size());
  const std::size_t ni = indices.size();
  const std::vector<DerivativePoint> grid =
      finished_rows(md, records, rows, path, "auvdx sensitivity",
                    [ni](const std::string& r) { return decode_derivative_point(r, ni); });
  return derivative_table(s.axis_values, ctrl, indices, s.limits, grid, dir);
}

std::vector<std::string> derivative_columns(const SweepTable& d) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < d.columns.size(); ++i)
    if (i % 3 != 0) out.push_back(d.columns[i]);  // INDEX, d_INDEX_d_x_g, d_INDEX_d_z_g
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
