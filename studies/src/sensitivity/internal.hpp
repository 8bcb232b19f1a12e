#pragma once
// Shared by the sensitivity sources (not part of the public API).
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "auvdx/core/run.hpp"
#include "auvdx/studies/figures.hpp"
#include "auvdx/studies/html.hpp"
#include "auvdx/studies/output_set.hpp"
#include "auvdx/studies/sensitivity.hpp"
#include "auvdx/tuning/estimators.hpp"

namespace auvdx::studies::sens_detail {

/// The base run of each controller (scenario, vehicle, gains, limits, duration applied).
struct SensInputs {
  std::vector<RunSpec> base;
  std::vector<std::string> controller_names;  ///< "qv", "cl"
};
/// Checks the flags that every method shares and loads the base runs.
SensInputs load_sens_inputs(const SensitivityConfig& cfg);

/// Refuses, before anything is created, a design whose results (Morris trajectories, Sobol
/// base rows, CG grid points, each run by `controllers` controllers with `factors` factors)
/// or bootstrap resamples would need more memory than cfg.memory_limit (check_study_size).
void check_design_size(const SensitivityConfig& cfg, std::size_t factors,
                       std::size_t controllers);

/// The common part of summary.json: command, scenario, controllers, limits, indices.
nlohmann::json summary_base(const SensitivityConfig& cfg, const SensInputs& in);

/// The fingerprint of the resolved runs and the method's settings (store.hpp): the scenario,
/// vehicle and gains as a sweep fingerprints them, the vehicle file's text when --vehicle
/// overrides it, and every setting that changes a result.
nlohmann::json fingerprint_base(const SensitivityConfig& cfg, const SensInputs& in);

/// "QV" for "qv".
std::string upper_name(const std::string& s);

/// A figure staged in the set: gnuplot body, stem, caption.
struct SensFigure {
  std::string stem, caption, body;
  int width = 820, height = 560;
};
/// Renders the figures into the set's staging area (one gnuplot process) and registers
/// stem.svg and stem.png of each; returns them, in order. Without gnuplot `note` says so and
/// none is returned; throws (render_figure_batch) when a figure cannot be rendered.
std::vector<SensFigure> stage_figures(OutputSet& set, const std::vector<SensFigure>& figs,
                                      std::string* note);

/// The figures and readings of the morris and sobol reports (screening_report.cpp).
SensFigure morris_figure(const std::string& ctrl, const std::string& index,
                         const std::vector<std::string>& names,
                         const std::vector<tuning::MorrisEffects>& me);
SensFigure sobol_figure(const std::string& ctrl, const std::string& index,
                        const std::vector<std::string>& names, const tuning::SobolIndices& s);
SensFigure convergence_figure(const std::string& ctrl, const std::string& index,
                              const std::vector<std::string>& names,
                              const std::vector<std::pair<std::size_t, tuning::SobolIndices>>& cv);
/// One sentence: which factors matter for `index` of controller `ctrl`.
std::string morris_reading(const std::string& ctrl, const std::string& index,
                           const std::vector<std::string>& names,
                           const std::vector<tuning::MorrisEffects>& me);
std::string sobol_reading(const std::string& ctrl, const std::string& index,
                          const std::vector<std::string>& names, const tuning::SobolIndices& s);

/// The page's figure section: each figure with its caption and a link to its PNG.
void add_figures(HtmlPage& pg, const std::vector<SensFigure>& figs, const std::string& note);

/// The one output set of a writer with a store directory, created before a stored study (it
/// holds DIR's lock); null otherwise.
std::unique_ptr<OutputSet> open_output_set(const ExecutionOptions& exec, bool replace);

/// Runs a plan through the runner and fills out.runs/resumed/sharded/notice. Returns true
/// when every point is there and the run is not sharded (the caller then analyses and writes).
template <class R>
bool run_sens_plan(const StudyPlan<R>& plan, const ExecutionOptions& exec,
                   std::vector<std::optional<R>>& stored, SensitivityResult& out) {
  const StoredOutcome so = run_plan(plan, exec, stored);
  out.runs = so.computed;
  out.resumed = so.resumed;
  if (exec.shard.active()) {
    out.sharded = true;
    out.notice = shard_notice(exec.store_dir, exec.shard, so);
    return false;
  }
  return so.complete;
}

SensitivityResult run_screening(const SensitivityConfig& cfg, const SensInputs& in,
                                const ExecutionOptions& exec, bool replace);
SensitivityResult run_local(const SensitivityConfig& cfg, const SensInputs& in,
                            const ExecutionOptions& exec, bool replace);
SensitivityResult run_local_grid(const SensitivityConfig& cfg, const SensInputs& in,
                                 const ExecutionOptions& exec, bool replace);

}  // namespace auvdx::studies::sens_detail
