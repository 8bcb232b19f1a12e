// `sensitivity --method morris|sobol`: a design over the unit cube of an uncertainty file's
// factors, one run per design row and controller (common rows for every controller), then
// Morris elementary effects or Sobol indices per index from tuning/estimators.hpp.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "auvdx/core/batch.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/tuning/estimators.hpp"
#include "auvdx/tuning/uncertainty.hpp"
#include "internal.hpp"

namespace auvdx::studies::sens_detail {

using nlohmann::json;

namespace {

struct DrawResult {
  RowStatus status = RowStatus::kOk;
  double diverged_at_s = 0;
  std::string reason;
  std::vector<double> factors;  ///< the drawn parameter values
  std::vector<double> indices;  ///< cfg.indices order
};

/// What a study needs to know of its design: the unit points, and the estimator.
struct Design {
  tuning::PointSet points;
  tuning::MorrisDesign morris;
  tuning::SaltelliDesign saltelli;
};

void check_morris(const SensitivityConfig& cfg, const tuning::UncertaintySpec& spec) {
  if (cfg.trajectories < 2)
    throw InputError("--trajectories", "trajectories",
                     std::to_string(cfg.trajectories) +
                         " is too few; allowed: at least 2 (σ and the bootstrap need two)");
  if (cfg.levels < 2 || cfg.levels % 2 != 0 || cfg.levels > 1000)
    throw InputError(
        "--levels", "levels",
        std::to_string(cfg.levels) + " is not allowed; allowed: an even number in [2, 1000]");
  for (std::size_t i = 0; i < spec.dimension(); ++i) {
    const tuning::DistKind k = spec.params[i].dist.kind();
    if (k == tuning::DistKind::kNormal || k == tuning::DistKind::kLognormal)
      throw InputError(spec.file, spec.params[i].key + "." + tuning::kDistNames.name(k),
                       spec.binding[i].name +
                           " has an unbounded distribution, but the Morris "
                           "grid reaches the unit points 0 and 1 (its far "
                           "tails); allowed with --method morris: uniform, "
                           "truncated_normal, discrete, fixed");
  }
}

void check_sobol(const SensitivityConfig& cfg, const tuning::UncertaintySpec& spec) {
  if (cfg.samples < 16)
    throw InputError("--samples", "samples",
                     std::to_string(cfg.samples) +
                         " base rows are too few; allowed: at least 16 (the convergence table "
                         "uses N/8)");
  if (cfg.sampling == tuning::SampleMethod::kSobol && (cfg.samples & (cfg.samples - 1)) != 0)
    throw InputError("--samples", "samples",
                     std::to_string(cfg.samples) +
                         " is not a power of two; allowed with --sampling sobol: 16, 32, 64, … "
                         "(the balance of the Sobol net needs 2^k rows), or --sampling random");
  if (cfg.sampling == tuning::SampleMethod::kSobol &&
      2 * spec.dimension() > tuning::sobol_max_dimension())
    throw InputError(
        cfg.uncertainty_file, "parameters",
        std::to_string(spec.dimension()) + " factors need " + std::to_string(2 * spec.dimension()) +
            " Sobol dimensions; allowed: at most " +
            std::to_string(tuning::sobol_max_dimension() / 2) + " factors, or --sampling random");
}

Design make_design(const SensitivityConfig& cfg, std::size_t d) {
  Design de;
  if (cfg.method == SensMethod::kMorris) {
    de.morris = tuning::morris_design(cfg.trajectories, d, cfg.levels, cfg.seed);
    de.points = de.morris.points;
  } else {
    de.saltelli = tuning::saltelli_design(cfg.sampling, cfg.samples, d, cfg.seed, cfg.second_order);
    de.points = de.saltelli.points;
  }
  return de;
}

std::string est_cells(const tuning::Estimate& e) {
  return fmt_exact(e.value) + "," + fmt_exact(e.lo) + "," + fmt_exact(e.hi);
}

/// The outputs of controller c and index k over the design rows.
std::vector<double> outputs(const std::vector<DrawResult>& res, std::size_t nc, std::size_t c,
                            std::size_t k) {
  std::vector<double> y(res.size() / nc);
  for (std::size_t row = 0; row < y.size(); ++row) y[row] = res[row * nc + c].indices[k];
  return y;
}

std::string samples_csv(const tuning::UncertaintySpec& spec, const SensitivityConfig& cfg,
                        const SensInputs& in, const std::vector<DrawResult>& res) {
  std::string out = "row,controller";
  for (std::size_t i = 0; i < spec.dimension(); ++i) (out += ',') += spec.binding[i].name;
  out += ",status,diverged_at_s";
  for (const std::string& ix : cfg.indices) (out += ',') += ix;
  out += "\n";
  const std::size_t nc = in.base.size();
  for (std::size_t p = 0; p < res.size(); ++p) {
    const DrawResult& r = res[p];
    out += std::to_string(p / nc) + "," + in.controller_names[p % nc];
    for (double v : r.factors) (out += ',') += fmt_exact(v);
    out += std::string(",") + to_string(r.status) + ",";
    if (r.status == RowStatus::kDiverged) out += fmt_exact(r.diverged_at_s);
    for (double v : r.indices) (out += ',') += fmt_exact(v);
    out += "\n";
  }
  return out;
}

}  // namespace

SensitivityOutcome run_screening(const SensitivityConfig& cfg, const SensInputs& in,
                                 const SensitivityRunOptions& opt) {
  const bool morris = cfg.method == SensMethod::kMorris;
  const tuning::UncertaintySpec spec = tuning::load_uncertainty(cfg.uncertainty_file);
  for (const RunSpec& b : in.base) spec.check_nominal(b);
  morris ? check_morris(cfg, spec) : check_sobol(cfg, spec);
  check_design_size(cfg, spec.dimension(), in.base.size(), opt);
  const std::size_t d = spec.dimension(), nc = in.base.size();
  const Design de = make_design(cfg, d);
  std::vector<IndexId> ids;
  for (const std::string& ix : cfg.indices) ids.push_back(resolve_index(ix, "--index"));
  Study<DrawResult> st;
  st.size = de.points.rows() * nc;
  // Point p's run, or nullopt with r marked infeasible; then r from the run's result.
  auto prepare = [&](std::size_t p, DrawResult& r) -> std::optional<RunSpec> {
    const RunSpec& base = in.base[p % nc];
    const std::span<const double> u = de.points.row(p / nc);
    try {
      r.factors = spec.values(base, u);
      return spec.binding.apply(base, r.factors, spec.file);
    } catch (const InputError& e) {
      r.status = RowStatus::kInfeasible;
      r.reason = e.key() + ": " + e.problem();
      return std::nullopt;
    }
  };
  auto fill = [&](DrawResult& r, const RunResult& rr) {
    r.status = rr.status.diverged ? RowStatus::kDiverged : RowStatus::kOk;
    r.diverged_at_s = rr.status.diverged_at_s;
    r.reason = rr.status.reason;
    for (IndexId id : ids) r.indices.push_back(rr.indices.at(id));
  };
  st.evaluate = [&](std::size_t p) {
    DrawResult r;
    if (std::optional<RunSpec> s = prepare(p, r)) fill(r, run(*s));
    return r;
  };
  // Several points at once: the feasible ones through run_batch (BatchMath::kExact: each
  // result is bit for bit its run(), so batching changes no number).
  st.evaluate_batch = [&](std::span<const std::size_t> points, std::span<DrawResult> res) {
    std::vector<RunSpec> specs;
    std::vector<std::size_t> slot;
    for (std::size_t k = 0; k < points.size(); ++k) {
      res[k] = DrawResult{};
      if (std::optional<RunSpec> s = prepare(points[k], res[k])) {
        specs.push_back(std::move(*s));
        slot.push_back(k);
      }
    }
    const std::vector<RunResult> rr = run_batch(specs, BatchMath::kExact);
    for (std::size_t j = 0; j < slot.size(); ++j) fill(res[slot[j]], rr[j]);
  };
  st.encode = [](const DrawResult& r) {
    return json{{"s", to_string(r.status)},
                {"t", r.diverged_at_s},
                {"r", r.reason},
                {"f", r.factors},
                {"v", r.indices}}
        .dump();
  };
  // Every field checked (RecordReader): an infeasible draw may lack its factors and has no
  // indices; any other has d factors and one value per index.
  st.decode = [d, ni = cfg.indices.size()](const std::string& t) {
    const RecordReader j(t);
    DrawResult r;
    r.status = parse_row_status(j.text("s"), "store record");
    r.diverged_at_s = j.number("t");
    r.reason = j.text("r");
    const bool infeasible = r.status == RowStatus::kInfeasible;
    r.factors = infeasible ? j.numbers("f", {0, d}) : j.numbers("f", d);
    r.indices = j.numbers("v", infeasible ? 0 : ni);
    return r;
  };
  std::vector<Column> cols{{"row", ColumnType::kInteger},
                           {"controller", ColumnType::kText},
                           {"status", ColumnType::kText},
                           {"diverged_at_s", ColumnType::kReal}};
  for (const std::string& n : spec.binding.names()) cols.push_back({n, ColumnType::kReal});
  for (const std::string& n : cfg.indices) cols.push_back({n, ColumnType::kReal});
  auto values = [&](std::size_t p, const DrawResult& r) {
    std::vector<Value> v{static_cast<long long>(p / nc), in.controller_names[p % nc],
                         std::string(to_string(r.status)),
                         r.status == RowStatus::kDiverged ? Value(r.diverged_at_s) : Value()};
    for (std::size_t i = 0; i < d; ++i)
      v.push_back(i < r.factors.size() ? Value(r.factors[i]) : Value());
    for (std::size_t k = 0; k < cfg.indices.size(); ++k)
      v.push_back(k < r.indices.size() ? Value(r.indices[k]) : Value());
    return v;
  };
  json fp = fingerprint_base(cfg, in);
  json factors = json::array();
  for (std::size_t i = 0; i < d; ++i)
    factors.push_back({{"name", spec.binding[i].name},
                       {"distribution", tuning::kDistNames.name(spec.params[i].dist.kind())},
                       {"parameters", spec.params[i].dist.parameters()},
                       {"probabilities", spec.params[i].dist.probabilities()},
                       {"relative", spec.params[i].relative}});
  fp["factors"] = factors;
  fp["seed"] = cfg.seed;
  if (morris) {
    fp["design"] = {{"trajectories", cfg.trajectories}, {"levels", cfg.levels}};
  } else {
    fp["design"] = {{"base_rows", cfg.samples},
                    {"sampling", tuning::kSampleMethodNames.name(cfg.sampling)},
                    {"second_order", cfg.second_order}};
  }
  std::unique_ptr<OutputSet> set = open_output_set(opt);
  std::vector<std::optional<DrawResult>> stored;
  SensitivityOutcome out;
  if (!run_with_store<DrawResult>(st, cols, values, fp, opt,
                                  std::string("sensitivity ") + kSensMethodNames.name(cfg.method),
                                  stored, out, study_batch_size(nc)))
    return out;
  out.complete = true;
  const std::vector<DrawResult> res = take_results(std::move(stored));
  for (std::size_t p = 0; p < res.size(); ++p) {
    if (res[p].status == RowStatus::kInfeasible)
      throw InputError(cfg.uncertainty_file, res[p].reason.substr(0, res[p].reason.find(':')),
                       "design row " + std::to_string(p / nc) + " (" + in.controller_names[p % nc] +
                           ") gives an infeasible vehicle: " + res[p].reason +
                           "; allowed: ranges in which every draw is a valid vehicle (narrow "
                           "them)");
    out.diverged += res[p].status == RowStatus::kDiverged ? 1 : 0;
  }
  const tuning::Bootstrap bs{0.95, cfg.resamples, cfg.seed};
  const std::vector<std::string> names = spec.binding.names();
  std::string table = morris ? "controller,index,factor,mu,mu_lo,mu_hi,mu_star,mu_star_lo,"
                               "mu_star_hi,sigma,sigma_lo,sigma_hi\n"
                             : "controller,index,factor,S1,S1_lo,S1_hi,ST,ST_lo,ST_hi\n";
  std::string conv = "controller,index,factor,N,S1,ST\n";
  std::string second = "controller,index,factor_i,factor_k,S2,S2_lo,S2_hi\n";
  std::vector<SensFigure> figs;
  std::vector<HtmlPage::Table> tables;
  std::vector<std::string> table_titles;
  for (std::size_t c = 0; c < nc; ++c) {
    const std::string& cn = in.controller_names[c];
    for (std::size_t k = 0; k < cfg.indices.size(); ++k) {
      const std::string& ix = cfg.indices[k];
      const std::vector<double> y = outputs(res, nc, c, k);
      HtmlPage::Table t;
      t.numeric = true;
      table_titles.push_back(upper_name(cn) + ": " + ix);
      if (morris) {
        const auto me = tuning::morris_effects(de.morris, y, bs);
        t.header = {"factor", "μ [95 % CI]", "μ* [95 % CI]", "σ [95 % CI]"};
        for (std::size_t i = 0; i < d; ++i) {
          table += cn + "," + ix + "," + names[i] + "," + est_cells(me[i].mu) + "," +
                   est_cells(me[i].mu_star) + "," + est_cells(me[i].sigma) + "\n";
          auto cell = [](const tuning::Estimate& e) {
            return fmt_num(e.value, 3) + " [" + fmt_num(e.lo, 3) + ", " + fmt_num(e.hi, 3) + "]";
          };
          t.rows.push_back({names[i], cell(me[i].mu), cell(me[i].mu_star), cell(me[i].sigma)});
        }
        figs.push_back(morris_figure(cn, ix, names, me));
        out.reading.push_back(morris_reading(cn, ix, names, me));
      } else {
        const auto si = tuning::sobol_indices(de.saltelli, y, bs);
        t.header = {"factor", "S_1 [95 % CI]", "S_T [95 % CI]"};
        for (std::size_t i = 0; i < d; ++i) {
          table += cn + "," + ix + "," + names[i] + "," + est_cells(si.first[i]) + "," +
                   est_cells(si.total[i]) + "\n";
          auto cell = [](const tuning::Estimate& e) {
            return fmt_num(e.value, 3) + " [" + fmt_num(e.lo, 3) + ", " + fmt_num(e.hi, 3) + "]";
          };
          t.rows.push_back({names[i], cell(si.first[i]), cell(si.total[i])});
          for (std::size_t q = i + 1; cfg.second_order && q < d; ++q)
            second += cn + "," + ix + "," + names[i] + "," + names[q] + "," +
                      est_cells(si.s2(i, q)) + "\n";
        }
        // Prefixes of the blocked design: N/8, N/4, N/2, N base rows.
        std::vector<std::pair<std::size_t, tuning::SobolIndices>> cv;
        for (std::size_t n = cfg.samples / 8; n <= cfg.samples; n *= 2) {
          tuning::SaltelliDesign sub = de.saltelli;
          sub.n = n;
          const std::size_t rows = n * sub.block_size();
          sub.points = tuning::PointSet(rows, de.saltelli.points.cols());
          for (std::size_t r = 0; r < rows; ++r) {
            const auto src = de.saltelli.points.row(r);
            std::copy(src.begin(), src.end(), sub.points.row(r).begin());
          }
          const std::span<const double> ys(y.data(), rows);
          cv.emplace_back(n, n == cfg.samples ? si : tuning::sobol_indices(sub, ys, bs));
          for (std::size_t i = 0; i < d; ++i)
            conv += cn + "," + ix + "," + names[i] + "," + std::to_string(n) + "," +
                    fmt_exact(cv.back().second.first[i].value) + "," +
                    fmt_exact(cv.back().second.total[i].value) + "\n";
        }
        figs.push_back(sobol_figure(cn, ix, names, si));
        figs.push_back(convergence_figure(cn, ix, names, cv));
        out.reading.push_back(sobol_reading(cn, ix, names, si));
      }
      tables.push_back(std::move(t));
    }
  }
  if (out.diverged > 0)
    out.reading.push_back(std::to_string(out.diverged) + " of " + std::to_string(res.size()) +
                          " runs diverged; their indices are those of the run up to the "
                          "divergence (samples.csv marks them).");
  if (!opt.writer) return out;
  json sum = summary_base(cfg, in);
  sum["format"] = std::string("auvdx-sensitivity-") + kSensMethodNames.name(cfg.method) + "-1";
  sum["uncertainty"] = cfg.uncertainty_file;
  sum["factors"] = names;
  sum["seed"] = cfg.seed;
  sum["bootstrap_resamples"] = cfg.resamples;
  sum["runs"] = res.size();
  sum["diverged"] = out.diverged;
  if (morris) {
    sum["trajectories"] = cfg.trajectories;
    sum["levels"] = cfg.levels;
    sum["delta"] = de.morris.delta;
  } else {
    sum["base_rows"] = cfg.samples;
    sum["sampling"] = tuning::kSampleMethodNames.name(cfg.sampling);
    sum["second_order"] = cfg.second_order;
  }
  set->write(morris ? "morris.csv" : "sobol.csv", table);
  if (!morris) set->write("sobol-convergence.csv", conv);
  if (!morris && cfg.second_order) set->write("sobol-second-order.csv", second);
  set->write("samples.csv", samples_csv(spec, cfg, in, res));
  set->write("summary.json", json_text(sum, "summary.json"));
  std::string note;
  figs = stage_figures(*set, figs, &note);
  HtmlPage pg(std::string("auvdx sensitivity: ") + (morris ? "Morris screening" : "Sobol indices"));
  pg.heading(1, morris ? "Morris screening" : "Sobol indices");
  pg.paragraph("Scenario " + in.base.front().name() + " (" + cfg.scenario_file + "), factors of " +
               cfg.uncertainty_file + ": " + join(names) + ". " + std::to_string(res.size()) +
               " runs: " +
               (morris ? std::to_string(cfg.trajectories) + " Morris trajectories on a " +
                             std::to_string(cfg.levels) + "-level grid"
                       : "a Saltelli design of " + std::to_string(cfg.samples) + " " +
                             tuning::kSampleMethodNames.name(cfg.sampling) + " base rows") +
               " for each controller, every controller on the same design rows. Intervals: 95 % "
               "percentile bootstrap (" +
               std::to_string(cfg.resamples) + " resamples).");
  pg.heading(2, "Reading").list(out.reading);
  for (std::size_t k = 0; k < tables.size(); ++k) pg.heading(2, table_titles[k]).table(tables[k]);
  pg.heading(2, "Figures");
  add_figures(pg, figs, note);
  std::string data = std::string("Data: <a href=\"") + (morris ? "morris" : "sobol") + ".csv\">" +
                     (morris ? "morris" : "sobol") + ".csv</a>, ";
  if (!morris) data += "<a href=\"sobol-convergence.csv\">sobol-convergence.csv</a>, ";
  if (!morris && cfg.second_order)
    data += "<a href=\"sobol-second-order.csv\">sobol-second-order.csv</a>, ";
  data += "<a href=\"samples.csv\">samples.csv</a>, <a href=\"summary.json\">summary.json</a>.";
  pg.paragraph_html(data);
  set->write("report.html", pg.str());
  set->commit();
  out.files = set->files();
  return out;
}

}  // namespace auvdx::studies::sens_detail
