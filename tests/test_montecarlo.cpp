// Monte Carlo robustness: the sampling chain against the nominal run, common random numbers,
// determinism across thread counts, failure counting on a case with a known answer, the
// output set, and the command's refusals of bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/montecarlo.hpp"
#include "auvdx/studies/output_set.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace auvdx;
using namespace auvdx::studies;
using auvdx::test::data;
using auvdx::test::files_of;
using auvdx::test::read_all;

// One temporary directory per test process, removed when it ends.
const fs::path& temp_root() {
  static const struct Root {
    fs::path path;
    Root() {
      std::string t = (fs::temp_directory_path() / "auvdx-test-montecarlo-XXXXXX").string();
      AUVDX_ASSERT(::mkdtemp(t.data()) != nullptr, "mkdtemp");
      path = t;
    }
    ~Root() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  } root;
  return root.path;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const fs::path p = temp_root() / name;
  std::ofstream(p) << text;
  return p.string();
}

/// A short run of a bundled scenario (duration_s seconds) with the given controller.
RunSpec short_run(const std::string& scenario, ControllerKind k, double duration_s,
                  const std::string& gains = "") {
  RunOverrides ov;
  ov.controller = k;
  if (!gains.empty()) ov.gains_file = data("gains/" + gains);
  return test::edit_scenario(test::setup(scenario, ov),
                             [&](Scenario& s) { s.duration_s = duration_s; });
}

std::vector<MonteCarloCase> qv_cl(double duration_s) {
  return {{"qv", short_run("qv-complex-1.yaml", ControllerKind::kQV, duration_s)},
          {"cl", short_run("qv-complex-1.yaml", ControllerKind::kCL, duration_s, "eq28-cl.yaml")}};
}

ExecutionOptions quiet(int jobs) {
  ExecutionOptions o;
  o.jobs = jobs;
  o.show_progress = false;
  return o;
}

const RunOutcome& row(const MonteCarloResult& r, std::size_t sample, std::size_t c,
                      std::size_t nc) {
  return *r.rows[montecarlo_point(sample, c, nc)];
}

TEST(MonteCarlo, ZeroVarianceFileRepeatsTheNominalRun) {
  // data/uncertainty/nominal.yaml fixes every entry at its nominal value (factor 1, offset 0).
  const MonteCarloInputs in =
      make_montecarlo_inputs(qv_cl(20), tuning::load_uncertainty(data("uncertainty/nominal.yaml")));
  MonteCarloSettings s;
  s.samples = 6;
  const MonteCarloResult r = run_montecarlo(in, s, quiet(2));
  ASSERT_TRUE(r.outcome.complete);
  for (std::size_t c = 0; c < 2; ++c) {
    const RunResult nominal = run(in.cases[c].nominal);
    std::vector<double> expected;
    for (const auto& kv : nominal.indices.named()) expected.push_back(kv.second);
    for (std::size_t k = 0; k < s.samples; ++k) {
      const RunOutcome& got = row(r, k, c, 2);
      EXPECT_EQ(got.status, nominal.status.diverged ? RunStatus::kDiverged : RunStatus::kOk);
      EXPECT_EQ(got.indices, expected) << "case " << c << " sample " << k;  // bit for bit
    }
  }
  // Zero spread: every quantile is the nominal value and the intervals are degenerate.
  const MonteCarloSummary sum = summarize_montecarlo(in, s, r);
  const IndexSummary& rms = sum.cases[0].indices[0];
  for (const tuning::Estimate& q : rms.quantiles) {
    EXPECT_EQ(q.value, row(r, 0, 0, 2).indices[0]);
    EXPECT_EQ(q.lo, q.value);
    EXPECT_EQ(q.hi, q.value);
  }
  EXPECT_LE(rms.stddev.value, 1e-12 * rms.mean.value);  // equal values, up to the mean's rounding
}

TEST(MonteCarlo, EveryControllerSeesTheSameDraws) {
  const MonteCarloInputs both = make_montecarlo_inputs(
      qv_cl(15), tuning::load_uncertainty(data("uncertainty/coefficients-20pct.yaml")));
  MonteCarloSettings s;
  s.samples = 8;
  s.seed = 42;
  const MonteCarloResult r = run_montecarlo(both, s, quiet(2));
  ASSERT_TRUE(r.outcome.complete);
  // The drawn plants are the same for QV and CL: every vehicle parameter of the draw.
  for (std::size_t k = 0; k < s.samples; ++k) {
    const RunSpec a = both.uncertainty.draw(both.cases[0].nominal, r.unit.row(k));
    const RunSpec b = both.uncertainty.draw(both.cases[1].nominal, r.unit.row(k));
    EXPECT_EQ(both.uncertainty.binding.values(a), both.uncertainty.binding.values(b));
    EXPECT_EQ(a.vehicle().x_g_m(), b.vehicle().x_g_m());
    EXPECT_EQ(a.vehicle().z_g_m(), b.vehicle().z_g_m());
  }
  // The draws do not depend on which controllers run: CL alone gets the same results.
  const MonteCarloInputs cl_only = make_montecarlo_inputs(
      {both.cases[1]}, tuning::load_uncertainty(data("uncertainty/coefficients-20pct.yaml")));
  const MonteCarloResult r1 = run_montecarlo(cl_only, s, quiet(1));
  for (std::size_t k = 0; k < s.samples; ++k) {
    EXPECT_EQ(row(r1, k, 0, 1).indices, row(r, k, 1, 2).indices) << k;
    EXPECT_EQ(row(r1, k, 0, 1).status, row(r, k, 1, 2).status) << k;
  }
  // samples.csv: the parameter columns of the two rows of each sample are equal.
  std::istringstream csv(montecarlo_samples_csv(both, s, r));
  std::string line, prev;
  std::getline(csv, line);  // header
  const std::size_t d = both.uncertainty.dimension();
  const auto params_of = [d](const std::string& l) {
    std::vector<std::string> f = split(l, ',');
    return std::vector<std::string>(f.begin() + 2, f.begin() + 2 + static_cast<long>(d));
  };
  for (std::size_t k = 0; k < s.samples; ++k) {
    std::string a, b;
    ASSERT_TRUE(std::getline(csv, a) && std::getline(csv, b));
    EXPECT_EQ(params_of(a), params_of(b)) << a << "\n" << b;
  }
}

TEST(MonteCarlo, SameBytesForOneAndTwoThreadsAndWithoutBatches) {
  const MonteCarloInputs in = make_montecarlo_inputs(
      qv_cl(15), tuning::load_uncertainty(data("uncertainty/coefficients-20pct.yaml")));
  MonteCarloSettings s;
  s.samples = 16;
  s.sampling = tuning::SampleMethod::kSobol;
  s.resamples = 200;
  const MonteCarloResult r1 = run_montecarlo(in, s, quiet(1));
  const MonteCarloResult r2 = run_montecarlo(in, s, quiet(2));
  ExecutionOptions single = quiet(2);
  single.batch = 1;  // one run per call instead of lane batches: the same numbers
  const MonteCarloResult r3 = run_montecarlo(in, s, single);
  EXPECT_EQ(montecarlo_samples_csv(in, s, r1), montecarlo_samples_csv(in, s, r2));
  EXPECT_EQ(montecarlo_samples_csv(in, s, r1), montecarlo_samples_csv(in, s, r3));
  EXPECT_EQ(montecarlo_summary_json(in, s, summarize_montecarlo(in, s, r1)).dump(),
            montecarlo_summary_json(in, s, summarize_montecarlo(in, s, r2)).dump());
}

TEST(MonteCarlo, FailureProbabilityCountsDivergedAndExceededRuns) {
  // initial_x_m takes 0, 20 or 500 m with equal weights: 500 m is beyond the divergence bound
  // (100 m position error), 20 m puts peak_x_e above the 10 m threshold, 0 m passes. So the
  // counts follow from the unit points alone: u < 1/3 passes, 1/3 ≤ u < 2/3 exceeds, u ≥ 2/3
  // diverges.
  const std::string file =
      write_temp("three-starts.yaml",
                 "parameters:\n"
                 "  - {name: initial_x_m, discrete: {values: [0, 20, 500]}}\n");
  const MonteCarloInputs in =
      make_montecarlo_inputs({{"qv", short_run("qv-linear.yaml", ControllerKind::kQV, 10)}},
                             tuning::load_uncertainty(file));
  MonteCarloSettings s;
  s.samples = 60;
  s.seed = 3;
  s.requirements = parse_requirements({"peak_x_e<=10"}, "code", "requirements");
  const MonteCarloResult r = run_montecarlo(in, s, quiet(2));
  std::size_t pass = 0, exceed = 0, diverge = 0;
  for (std::size_t k = 0; k < s.samples; ++k) {
    const double u = r.unit(k, 0);
    ASSERT_GT(std::abs(u - 1.0 / 3), 1e-9);
    ASSERT_GT(std::abs(u - 2.0 / 3), 1e-9);
    (u < 1.0 / 3 ? pass : u < 2.0 / 3 ? exceed : diverge) += 1;
  }
  ASSERT_GT(pass * exceed * diverge, 0u);  // the seed exercises all three
  const CaseSummary c = summarize_montecarlo(in, s, r).cases[0];
  EXPECT_EQ(c.ok, pass + exceed);
  EXPECT_EQ(c.diverged, diverge);
  EXPECT_EQ(c.exceeded, exceed);
  EXPECT_EQ(c.failed, exceed + diverge);
  const tuning::Estimate w = tuning::wilson(exceed + diverge, s.samples);
  EXPECT_EQ(c.p_failure.value, w.value);
  EXPECT_EQ(c.p_failure.lo, w.lo);
  EXPECT_EQ(c.p_failure.hi, w.hi);
  // The index estimates use the ok runs only (diverged runs have no meaningful indices).
  EXPECT_EQ(c.indices[0].n, pass + exceed);
  // The settling table ends with N and agrees with the full estimate there.
  const MonteCarloSummary sum = summarize_montecarlo(in, s, r);
  ASSERT_FALSE(sum.settling.empty());
  EXPECT_EQ(sum.settling.back().n, s.samples);
  EXPECT_EQ(sum.settling.front().n, 2u);
  EXPECT_EQ(sum.settling.back().p_failure[0].value, w.value);
}

TEST(MonteCarlo, InfeasibleDrawIsCountedApartNotAsFailure) {
  // z_g = 5 m makes M of ROPOS indefinite (m z_g exceeds what the pitch inertia allows): that
  // vehicle cannot exist, which says nothing about the controller. z_g = 0.1 m is its own.
  const std::string file = write_temp(
      "outside-hull.yaml", "parameters:\n  - {name: z_g, discrete: {values: [0.1, 5]}}\n");
  const MonteCarloInputs in =
      make_montecarlo_inputs({{"qv", short_run("qv-linear.yaml", ControllerKind::kQV, 5)}},
                             tuning::load_uncertainty(file));
  MonteCarloSettings s;
  s.samples = 12;
  const MonteCarloResult r = run_montecarlo(in, s, quiet(1));
  std::size_t outside = 0;
  for (std::size_t k = 0; k < s.samples; ++k) outside += r.unit(k, 0) >= 0.5 ? 1 : 0;
  ASSERT_GT(outside * (s.samples - outside), 0u);  // the seed draws both values
  const CaseSummary c = summarize_montecarlo(in, s, r).cases[0];
  EXPECT_EQ(c.infeasible, outside);
  EXPECT_EQ(c.failed, 0u);
  EXPECT_EQ(c.ok + c.diverged, s.samples - outside);
  for (std::size_t k = 0; k < s.samples; ++k) {
    const RunOutcome& rr = row(r, k, 0, 1);
    if (rr.status != RunStatus::kInfeasible) continue;
    EXPECT_NE(rr.reason.find("not positive definite"), std::string::npos) << rr.reason;
    EXPECT_TRUE(rr.indices.empty());
  }
}

TEST(MonteCarlo, OutputsAppearAsOneSetUnderAPrefix) {
  const MonteCarloInputs in = make_montecarlo_inputs(
      qv_cl(10), tuning::load_uncertainty(data("uncertainty/coefficients-20pct.yaml")));
  MonteCarloSettings s;
  s.samples = 8;
  s.resamples = 100;
  const MonteCarloResult r = run_montecarlo(in, s, quiet(2));
  const fs::path dir = temp_root() / "set";
  {
    OutputSet set(dir.string(), "test");
    stage_montecarlo_outputs(set, "montecarlo", in, s, r);
    // Nothing is in DIR before the commit.
    EXPECT_FALSE(fs::exists(dir / "montecarlo"));
    set.commit();
  }
  const std::vector<std::string> listed = manifest_files(dir.string());
  for (const char* f :
       {"montecarlo/samples.csv", "montecarlo/summary.json", "montecarlo/report.html"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
    EXPECT_NE(std::find(listed.begin(), listed.end(), f), listed.end()) << f;
  }
  const nlohmann::json j = nlohmann::json::parse(read_all(dir / "montecarlo/summary.json"));
  EXPECT_EQ(j["format"], "auvdx-montecarlo-1");
  EXPECT_EQ(j["settings"]["samples"], 8);
  for (const char* c : {"qv", "cl"}) {
    for (const std::string& k : Indices::names())
      EXPECT_TRUE(j["cases"][c]["indices"].contains(k)) << c << " " << k;
    EXPECT_EQ(j["cases"][c]["indices"]["RMS_e_L"]["quantiles"].size(), 5u);
  }
  EXPECT_EQ(j["paired"][0]["difference"], "qv - cl");
  if (gnuplot_available()) {
    EXPECT_TRUE(fs::exists(dir / "montecarlo/figures/ecdf-RMS_e_L.png"));
    EXPECT_TRUE(fs::exists(dir / "montecarlo/figures/hist-MIAC_tau_u.svg"));
    EXPECT_TRUE(fs::exists(dir / "montecarlo/figures/settling-failure.png"));
    const std::string html = read_all(dir / "montecarlo/report.html");
    EXPECT_NE(html.find("src=\"figures/ecdf-RMS_e_L.png\""), std::string::npos);
  }
}

TEST(MonteCarlo, InputsAreChecked) {
  const auto err = [](const auto& f) {
    try {
      f();
    } catch (const InputError& e) {
      return e.file() + " | " + e.key() + " | " + e.problem();
    }
    return std::string("no error");
  };
  const tuning::UncertaintySpec u =
      tuning::load_uncertainty(data("uncertainty/coefficients-20pct.yaml"));
  MonteCarloSettings s;
  s.samples = 1;
  EXPECT_NE(err([&] { check_montecarlo_settings(s, u); }).find("--samples | samples"),
            std::string::npos);
  s.samples = 1000;
  s.sampling = tuning::SampleMethod::kSobol;
  const std::string sobol = err([&] { check_montecarlo_settings(s, u); });
  EXPECT_NE(sobol.find("power of two"), std::string::npos) << sobol;
  EXPECT_NE(sobol.find("1024"), std::string::npos) << sobol;
  s.samples = 1024;
  EXPECT_EQ(err([&] { check_montecarlo_settings(s, u); }), "no error");
  // Duplicate and unsafe labels.
  const auto cases = qv_cl(5);
  EXPECT_NE(err([&] {
              make_montecarlo_inputs({cases[0], cases[0]}, u);
            }).find("twice"),
            std::string::npos);
  EXPECT_NE(err([&] {
              make_montecarlo_inputs({{"a'b", cases[0].nominal}}, u);
            }).find("label"),
            std::string::npos);
  // A relative entry that leaves the allowed range for this vehicle names the file and key.
  const std::string bad =
      write_temp("negative-mass.yaml",
                 "parameters:\n  - {name: mass_kg, relative: true, uniform: {lo: -1, hi: 1.2}}\n");
  const std::string msg =
      err([&] { make_montecarlo_inputs(qv_cl(5), tuning::load_uncertainty(bad)); });
  EXPECT_NE(msg.find(bad + " | parameters[0]"), std::string::npos) << msg;
}

// ---- the command ---------------------------------------------------------------------------

struct Outcome {
  int code;
  std::string err;
};

Outcome auvdx_cmd(const std::string& args) {
  const fs::path err = temp_root() / "stderr.txt";
  const std::string cmd =
      std::string(AUVDX_BIN) + " montecarlo " + args + " > /dev/null 2> " + err.string();
  const int st = std::system(cmd.c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, read_all(err)};
}

TEST(MonteCarloCli, BadInputExitsWith2NamingTheFlagAndWritesNothing) {
  const std::string base = "--scenario " + data("scenarios/qv-linear.yaml") + " --uncertainty " +
                           data("uncertainty/coefficients-20pct.yaml") + " --out ";
  const fs::path out = temp_root() / "refused";
  const struct {
    std::string args, expect;
  } cases[] = {
      {"--controllers qv,xx", "--controllers"},
      {"--controllers qv,open-loop", "open loop"},
      {"--samples 1", "--samples"},
      {"--samples -5", "--samples"},
      {"--sampling sobol --samples 100", "power of two"},
      {"--sampling halton", "--sampling"},
      {"--seed -1", "--seed"},
      {"--threshold 'RMS_e_L<=abc'", "--threshold"},
      {"--require 'RMS_e_L<=abc'", "--require"},
      {"--require 'RMS_e_L=1'", "old --threshold spelling"},
      {"--gains xx=foo.yaml", "--gains"},
  };
  for (const auto& c : cases) {
    const Outcome o = auvdx_cmd(base + out.string() + " " + c.args);
    EXPECT_EQ(o.code, 2) << c.args << "\n" << o.err;
    EXPECT_NE(o.err.find(c.expect), std::string::npos) << c.args << "\n" << o.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // An uncertainty file that does not fit the vehicle: ±20 % on x_g of a vehicle whose x_g is 0
  // (REMUS 100) has no spread; refused naming the file and the entry.
  const std::string unc = data("uncertainty/coefficients-20pct.yaml");
  const Outcome o = auvdx_cmd("--scenario " + data("scenarios/qv-linear.yaml") + " --vehicle " +
                              data("vehicles/remus100.yaml") + " --uncertainty " + unc + " --out " +
                              out.string());
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_NE(o.err.find(unc), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("parameters["), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(MonteCarloCli, InterruptedRunResumesToTheBytesOfAnUninterruptedOne) {
  const std::string unc =
      write_temp("short.yaml",
                 "parameters:\n"
                 "  - {name: duration_s, fixed: 5}\n"
                 "  - {name: z_g, relative: true, uniform: {lo: 0.8, hi: 1.2}}\n");
  const auto args = [&](const fs::path& out) {
    return "--scenario " + data("scenarios/qv-linear.yaml") + " --uncertainty " + unc +
           " --samples 8 --gains qv=" + data("gains/eq26-qv-linear.yaml") +
           " --gains cl=" + data("gains/eq28-cl.yaml") + " --threshold 'RMS_e_L<=100' --out " +
           out.string();
  };
  const fs::path out = temp_root() / "cli", whole = temp_root() / "cli-whole";
  const Outcome stopped = auvdx_cmd(args(out) + " --max-points 3 --jobs 1");
  EXPECT_EQ(stopped.code, 1) << stopped.err;
  EXPECT_NE(stopped.err.find("resume"), std::string::npos) << stopped.err;
  EXPECT_FALSE(fs::exists(out / "samples.csv"));
  EXPECT_TRUE(fs::exists(out / "store.sqlite"));
  const Outcome resumed = auvdx_cmd(args(out) + " --jobs 2");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  ASSERT_EQ(auvdx_cmd(args(whole)).code, 0);
  const auto a = files_of(out), b = files_of(whole);
  for (const char* f : {"samples.csv", "summary.json", "report.html"}) {
    ASSERT_TRUE(a.count(f) && b.count(f)) << f;
    EXPECT_EQ(a.at(f), b.at(f)) << f;
  }
  // 8 draws × 2 controllers + the header.
  EXPECT_EQ(std::count(a.at("samples.csv").begin(), a.at("samples.csv").end(), '\n'), 17);
  // Other inputs on the same DIR are refused, naming what differs.
  const Outcome other = auvdx_cmd(args(out) + " --seed 2");
  EXPECT_EQ(other.code, 2) << other.err;
  EXPECT_NE(other.err.find("seed"), std::string::npos) << other.err;
}

TEST(MonteCarloCli, ShardsMergedGiveTheBytesOfOneRun) {
  const std::string unc = write_temp("shard.yaml",
                                     "parameters:\n"
                                     "  - {name: duration_s, fixed: 5}\n"
                                     "  - {name: W, uniform: {lo: 0.0, hi: 0.4}}\n");
  const std::string args = "--scenario " + data("scenarios/qv-linear.yaml") + " --uncertainty " +
                           unc + " --samples 8 --out ";
  const fs::path s1 = temp_root() / "shard1", s2 = temp_root() / "shard2",
                 merged = temp_root() / "merged", whole = temp_root() / "whole";
  const Outcome a = auvdx_cmd(args + s1.string() + " --shard 1/2");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_FALSE(fs::exists(s1 / "samples.csv"));  // a shard writes no outputs
  ASSERT_EQ(auvdx_cmd(args + s2.string() + " --shard 2/2").code, 0);
  const std::string merge = std::string(AUVDX_BIN) + " merge --out " + merged.string() + " " +
                            s1.string() + " " + s2.string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(merge.c_str()), 0);
  ASSERT_EQ(auvdx_cmd(args + whole.string()).code, 0);
  const auto m = files_of(merged), w = files_of(whole);
  for (const char* f : {"samples.csv", "summary.json", "report.html"}) {
    ASSERT_TRUE(m.count(f) && w.count(f)) << f;
    EXPECT_EQ(m.at(f), w.at(f)) << f;
  }
}

}  // namespace
