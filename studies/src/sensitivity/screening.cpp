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

std::string est_text(const tuning::Estimate& e) {
  return fmt_num(e.value, 3) + " [" + fmt_num(e.lo, 3) + ", " + fmt_num(e.hi, 3) + "]";
}

/// A screening study: its factors, its design and where its indices sit in a RunOutcome.
struct Screening {
  bool morris = true;
  tuning::UncertaintySpec spec;
  Design design;
  std::vector<std::size_t> pos;  ///< cfg.indices' positions in Indices::names()
};

Screening prepare(const SensitivityConfig& cfg, const SensInputs& in) {
  Screening sc;
  sc.morris = cfg.method == SensMethod::kMorris;
  sc.spec = tuning::load_uncertainty(cfg.uncertainty_file);
  for (const RunSpec& b : in.base) sc.spec.check_nominal(b);
  sc.morris ? check_morris(cfg, sc.spec) : check_sobol(cfg, sc.spec);
  check_design_size(cfg, sc.spec.dimension(), in.base.size());
  sc.design = make_design(cfg, sc.spec.dimension());
  for (const std::string& ix : cfg.indices)
    sc.pos.push_back(index_position(resolve_index(ix, "--index")));
  return sc;
}

/// The drawn factor values of design point p (those of the unit row under p's base run).
std::vector<double> factors_of(const Screening& sc, const SensInputs& in, std::size_t p) {
  const std::size_t nc = in.base.size();
  return sc.spec.values(in.base[p % nc], sc.design.points.row(p / nc));
}

json screening_fingerprint(const SensitivityConfig& cfg, const SensInputs& in,
                           const Screening& sc) {
  json fp = fingerprint_base(cfg, in);
  json factors = json::array();
  const tuning::UncertaintySpec& spec = sc.spec;
  for (std::size_t i = 0; i < spec.dimension(); ++i)
    factors.push_back({{"name", spec.binding[i].name},
                       {"distribution", tuning::kDistNames.name(spec.params[i].dist.kind())},
                       {"parameters", spec.params[i].dist.parameters()},
                       {"probabilities", spec.params[i].dist.probabilities()},
                       {"relative", spec.params[i].relative}});
  fp["factors"] = factors;
  fp["seed"] = cfg.seed;
  if (sc.morris) {
    fp["design"] = {{"trajectories", cfg.trajectories}, {"levels", cfg.levels}};
  } else {
    fp["design"] = {{"base_rows", cfg.samples},
                    {"sampling", tuning::kSampleMethodNames.name(cfg.sampling)},
                    {"second_order", cfg.second_order}};
  }
  return fp;
}

/// The design's runs as a plan: point p is design row p / nc under controller p % nc.
StudyPlan<RunOutcome> screening_plan(const SensitivityConfig& cfg, const SensInputs& in,
                                     const Screening& sc) {
  const std::size_t nc = in.base.size(), d = sc.spec.dimension();
  StudyPlan<RunOutcome> plan;
  plan.study = point_study(sc.design.points.rows() * nc, [&sc, &in, nc](std::size_t p) {
    return sc.spec.binding.apply(in.base[p % nc], factors_of(sc, in, p), sc.spec.file);
  });
  plan.name = "sensitivity";
  plan.label = std::string("sensitivity ") + kSensMethodNames.name(cfg.method);
  plan.fingerprint = screening_fingerprint(cfg, in, sc);
  plan.columns = {{"row", ColumnType::kInteger},
                  {"controller", ColumnType::kText},
                  {"status", ColumnType::kText},
                  {"diverged_at_s", ColumnType::kReal}};
  for (const std::string& n : sc.spec.binding.names())
    plan.columns.push_back({n, ColumnType::kReal});
  for (const std::string& n : cfg.indices) plan.columns.push_back({n, ColumnType::kReal});
  plan.values = [&sc, &in, nc, d](std::size_t p, const RunOutcome& r) {
    std::vector<Value> v{static_cast<long long>(p / nc), in.controller_names[p % nc],
                         std::string(to_string(r.status)),
                         r.status == RunStatus::kDiverged ? Value(r.diverged_at_s) : Value()};
    std::vector<double> f;
    try {
      f = factors_of(sc, in, p);
    } catch (const InputError&) {  // a draw outside a parameter's range: no values
    }
    for (std::size_t i = 0; i < d; ++i) v.push_back(i < f.size() ? Value(f[i]) : Value());
    for (std::size_t k : sc.pos) v.push_back(k < r.indices.size() ? Value(r.indices[k]) : Value());
    return v;
  };
  plan.batch = study_batch_size(nc);
  return plan;
}

/// The outputs of controller c and index position k over the design rows.
std::vector<double> outputs(const std::vector<RunOutcome>& res, std::size_t nc, std::size_t c,
                            std::size_t k) {
  std::vector<double> y(res.size() / nc);
  for (std::size_t row = 0; row < y.size(); ++row) y[row] = res[row * nc + c].indices[k];
  return y;
}

/// The Sobol indices on the prefixes N/8, N/4, N/2, N of the blocked design.
std::vector<std::pair<std::size_t, tuning::SobolIndices>> sobol_convergence(
    const SensitivityConfig& cfg, const Design& de, const std::vector<double>& y,
    const tuning::SobolIndices& full, const tuning::Bootstrap& bs) {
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
    cv.emplace_back(n, n == cfg.samples ? full : tuning::sobol_indices(sub, ys, bs));
  }
  return cv;
}

/// The estimates of complete results, and the reading; an infeasible design row is refused.
void analyze(const SensitivityConfig& cfg, const SensInputs& in, const Screening& sc,
             SensitivityResult& out) {
  const std::size_t nc = in.base.size();
  for (std::size_t p = 0; p < out.points.size(); ++p) {
    const RunOutcome& r = out.points[p];
    if (r.status == RunStatus::kInfeasible)
      throw InputError(cfg.uncertainty_file, r.reason.substr(0, r.reason.find(':')),
                       "design row " + std::to_string(p / nc) + " (" + in.controller_names[p % nc] +
                           ") gives an infeasible vehicle: " + r.reason +
                           "; allowed: ranges in which every draw is a valid vehicle (narrow "
                           "them)");
    out.diverged += r.status == RunStatus::kDiverged ? 1 : 0;
  }
  const tuning::Bootstrap bs{0.95, cfg.resamples, cfg.seed};
  out.factors = sc.spec.binding.names();
  out.morris_delta = sc.morris ? sc.design.morris.delta : 0.0;
  for (std::size_t c = 0; c < nc; ++c) {
    const std::string& cn = in.controller_names[c];
    for (std::size_t k = 0; k < cfg.indices.size(); ++k) {
      const std::string& ix = cfg.indices[k];
      const std::vector<double> y = outputs(out.points, nc, c, sc.pos[k]);
      if (sc.morris) {
        out.morris.push_back({cn, ix, tuning::morris_effects(sc.design.morris, y, bs)});
        out.reading.push_back(morris_reading(cn, ix, out.factors, out.morris.back().effects));
      } else {
        SobolResult r{cn, ix, tuning::sobol_indices(sc.design.saltelli, y, bs), {}};
        r.convergence = sobol_convergence(cfg, sc.design, y, r.indices, bs);
        out.sobol.push_back(std::move(r));
        out.reading.push_back(sobol_reading(cn, ix, out.factors, out.sobol.back().indices));
      }
    }
  }
  if (out.diverged > 0)
    out.reading.push_back(std::to_string(out.diverged) + " of " +
                          std::to_string(out.points.size()) +
                          " runs diverged; their indices are those of the run up to the "
                          "divergence (samples.csv marks them).");
}

std::string samples_csv(const SensitivityConfig& cfg, const SensInputs& in, const Screening& sc,
                        const std::vector<RunOutcome>& res) {
  std::string out = "row,controller";
  for (const std::string& n : sc.spec.binding.names()) (out += ',') += n;
  out += ",status,diverged_at_s";
  for (const std::string& ix : cfg.indices) (out += ',') += ix;
  out += "\n";
  const std::size_t nc = in.base.size();
  for (std::size_t p = 0; p < res.size(); ++p) {
    const RunOutcome& r = res[p];
    out += std::to_string(p / nc) + "," + in.controller_names[p % nc];
    for (double v : factors_of(sc, in, p)) (out += ',') += fmt_exact(v);
    out += std::string(",") + to_string(r.status) + ",";
    if (r.status == RunStatus::kDiverged) out += fmt_exact(r.diverged_at_s);
    for (std::size_t k : sc.pos) (out += ',') += fmt_exact(r.indices[k]);
    out += "\n";
  }
  return out;
}

/// morris.csv, or sobol.csv, sobol-convergence.csv and sobol-second-order.csv.
void write_estimates(OutputSet& set, const SensitivityConfig& cfg, const SensitivityResult& r) {
  const std::vector<std::string>& names = r.factors;
  if (cfg.method == SensMethod::kMorris) {
    std::string t =
        "controller,index,factor,mu,mu_lo,mu_hi,mu_star,mu_star_lo,mu_star_hi,sigma,sigma_lo,"
        "sigma_hi\n";
    for (const MorrisResult& m : r.morris)
      for (std::size_t i = 0; i < names.size(); ++i)
        t += m.controller + "," + m.index + "," + names[i] + "," + est_cells(m.effects[i].mu) +
             "," + est_cells(m.effects[i].mu_star) + "," + est_cells(m.effects[i].sigma) + "\n";
    set.write("morris.csv", t);
    return;
  }
  std::string t = "controller,index,factor,S1,S1_lo,S1_hi,ST,ST_lo,ST_hi\n";
  std::string conv = "controller,index,factor,N,S1,ST\n";
  std::string second = "controller,index,factor_i,factor_k,S2,S2_lo,S2_hi\n";
  for (const SobolResult& s : r.sobol) {
    const std::string pre = s.controller + "," + s.index + ",";
    for (std::size_t i = 0; i < names.size(); ++i) {
      t += pre + names[i] + "," + est_cells(s.indices.first[i]) + "," +
           est_cells(s.indices.total[i]) + "\n";
      for (std::size_t q = i + 1; cfg.second_order && q < names.size(); ++q)
        second += pre + names[i] + "," + names[q] + "," + est_cells(s.indices.s2(i, q)) + "\n";
    }
    for (const auto& [n, si] : s.convergence)
      for (std::size_t i = 0; i < names.size(); ++i)
        conv += pre + names[i] + "," + std::to_string(n) + "," + fmt_exact(si.first[i].value) +
                "," + fmt_exact(si.total[i].value) + "\n";
  }
  set.write("sobol.csv", t);
  set.write("sobol-convergence.csv", conv);
  if (cfg.second_order) set.write("sobol-second-order.csv", second);
}

json screening_summary(const SensitivityConfig& cfg, const SensInputs& in, const Screening& sc,
                       const SensitivityResult& r) {
  json sum = summary_base(cfg, in);
  sum["format"] = std::string("auvdx-sensitivity-") + kSensMethodNames.name(cfg.method) + "-1";
  sum["uncertainty"] = cfg.uncertainty_file;
  sum["factors"] = r.factors;
  sum["seed"] = cfg.seed;
  sum["bootstrap_resamples"] = cfg.resamples;
  sum["runs"] = r.points.size();
  sum["diverged"] = r.diverged;
  if (sc.morris) {
    sum["trajectories"] = cfg.trajectories;
    sum["levels"] = cfg.levels;
    sum["delta"] = r.morris_delta;
  } else {
    sum["base_rows"] = cfg.samples;
    sum["sampling"] = tuning::kSampleMethodNames.name(cfg.sampling);
    sum["second_order"] = cfg.second_order;
  }
  return sum;
}

/// The page's tables (one per controller and index) and figures.
void screening_tables(HtmlPage& pg, const SensitivityResult& r, bool morris) {
  const std::vector<std::string>& names = r.factors;
  const std::size_t n = morris ? r.morris.size() : r.sobol.size();
  for (std::size_t k = 0; k < n; ++k) {
    HtmlPage::Table t;
    t.numeric = true;
    const std::string& cn = morris ? r.morris[k].controller : r.sobol[k].controller;
    const std::string& ix = morris ? r.morris[k].index : r.sobol[k].index;
    if (morris) {
      t.header = {"factor", "μ [95 % CI]", "μ* [95 % CI]", "σ [95 % CI]"};
      for (std::size_t i = 0; i < names.size(); ++i) {
        const tuning::MorrisEffects& e = r.morris[k].effects[i];
        t.rows.push_back({names[i], est_text(e.mu), est_text(e.mu_star), est_text(e.sigma)});
      }
    } else {
      t.header = {"factor", "S_1 [95 % CI]", "S_T [95 % CI]"};
      for (std::size_t i = 0; i < names.size(); ++i)
        t.rows.push_back({names[i], est_text(r.sobol[k].indices.first[i]),
                          est_text(r.sobol[k].indices.total[i])});
    }
    pg.heading(2, upper_name(cn) + ": " + ix).table(t);
  }
}

std::vector<SensFigure> screening_figures(const SensitivityResult& r) {
  std::vector<SensFigure> figs;
  for (const MorrisResult& m : r.morris)
    figs.push_back(morris_figure(m.controller, m.index, r.factors, m.effects));
  for (const SobolResult& s : r.sobol) {
    figs.push_back(sobol_figure(s.controller, s.index, r.factors, s.indices));
    figs.push_back(convergence_figure(s.controller, s.index, r.factors, s.convergence));
  }
  return figs;
}

/// Writes the output set of complete results (the caller commits).
void write_screening(OutputSet& set, const SensitivityConfig& cfg, const SensInputs& in,
                     const Screening& sc, const SensitivityResult& r) {
  const bool morris = sc.morris;
  write_estimates(set, cfg, r);
  set.write("samples.csv", samples_csv(cfg, in, sc, r.points));
  set.write("summary.json", json_text(screening_summary(cfg, in, sc, r), "summary.json"));
  std::string note;
  const std::vector<SensFigure> figs = stage_figures(set, screening_figures(r), &note);
  HtmlPage pg(std::string("auvdx sensitivity: ") + (morris ? "Morris screening" : "Sobol indices"));
  pg.heading(1, morris ? "Morris screening" : "Sobol indices");
  pg.paragraph("Scenario " + in.base.front().name() + " (" + cfg.scenario_file + "), factors of " +
               cfg.uncertainty_file + ": " + join(r.factors) + ". " +
               std::to_string(r.points.size()) + " runs: " +
               (morris ? std::to_string(cfg.trajectories) + " Morris trajectories on a " +
                             std::to_string(cfg.levels) + "-level grid"
                       : "a Saltelli design of " + std::to_string(cfg.samples) + " " +
                             tuning::kSampleMethodNames.name(cfg.sampling) + " base rows") +
               " for each controller, every controller on the same design rows. Intervals: 95 % "
               "percentile bootstrap (" +
               std::to_string(cfg.resamples) + " resamples).");
  pg.heading(2, "Reading").list(r.reading);
  screening_tables(pg, r, morris);
  pg.heading(2, "Figures");
  add_figures(pg, figs, note);
  const std::string stem = morris ? "morris" : "sobol";
  std::string data = "Data: <a href=\"" + stem + ".csv\">" + stem + ".csv</a>, ";
  if (!morris) data += "<a href=\"sobol-convergence.csv\">sobol-convergence.csv</a>, ";
  if (!morris && cfg.second_order)
    data += "<a href=\"sobol-second-order.csv\">sobol-second-order.csv</a>, ";
  data += "<a href=\"samples.csv\">samples.csv</a>, <a href=\"summary.json\">summary.json</a>.";
  pg.paragraph_html(data);
  set.write("report.html", pg.str());
}

}  // namespace

SensitivityResult run_screening(const SensitivityConfig& cfg, const SensInputs& in,
                                const ExecutionOptions& exec, bool replace) {
  const Screening sc = prepare(cfg, in);
  std::unique_ptr<OutputSet> set = open_output_set(exec, replace);
  std::vector<std::optional<RunOutcome>> stored;
  SensitivityResult out;
  if (!run_sens_plan(screening_plan(cfg, in, sc), exec, stored, out)) return out;
  out.complete = true;
  out.points = take_results(std::move(stored));
  analyze(cfg, in, sc, out);
  if (!set) return out;
  write_screening(*set, cfg, in, sc, out);
  set->commit();
  out.files = set->files();
  return out;
}

}  // namespace auvdx::studies::sens_detail
