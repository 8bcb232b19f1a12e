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
/// or bootstrap resamples would need more memory than opt.memory_limit (check_study_size).
void check_design_size(const SensitivityConfig& cfg, std::size_t factors, std::size_t controllers,
                       const SensitivityRunOptions& opt);

/// The common part of summary.json: command, scenario, controllers, limits, indices.
nlohmann::json summary_base(const SensitivityConfig& cfg, const SensInputs& in);

/// The fingerprint of the resolved runs and the method's settings (store.hpp): the scenario,
/// vehicle and gains as a sweep fingerprints them, the vehicle file's text when --vehicle
/// overrides it, and every setting that changes a result.
nlohmann::json fingerprint_base(const SensitivityConfig& cfg, const SensInputs& in);

/// Runs `study` through the store of opt.out_dir (resume, shards), holding the writer's
/// output set; fills out.runs/resumed/sharded/notice. Returns true when every point is there
/// and the run is not sharded (the caller then writes its outputs into `set`).
template <class R>
bool run_with_store(const Study<R>& study, const std::vector<Column>& columns,
                    std::function<std::vector<Value>(std::size_t, const R&)> values,
                    const nlohmann::json& fingerprint, const SensitivityRunOptions& opt,
                    const std::string& label, std::vector<std::optional<R>>& stored,
                    SensitivityOutcome& out, std::size_t batch = 1);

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

/// The engine options of a run (jobs, stop, backend, progress on stderr under `label`).
/// run_with_store evaluates `batch` points per call of the study's evaluate_batch (1: one by
/// one).
struct EngineRun {
  EngineOptions eo;
  std::shared_ptr<void> progress;  ///< keeps the Progress alive
};
EngineRun engine_options(const SensitivityRunOptions& opt, const std::string& label,
                         std::size_t total);

/// The one output set of a writer, created before a stored study (it holds DIR's lock).
std::unique_ptr<OutputSet> open_output_set(const SensitivityRunOptions& opt);

SensitivityOutcome run_screening(const SensitivityConfig& cfg, const SensInputs& in,
                                 const SensitivityRunOptions& opt);
SensitivityOutcome run_local(const SensitivityConfig& cfg, const SensInputs& in,
                             const SensitivityRunOptions& opt);
SensitivityOutcome run_local_grid(const SensitivityConfig& cfg, const SensInputs& in,
                                  const SensitivityRunOptions& opt);

template <class R>
bool run_with_store(const Study<R>& study, const std::vector<Column>& columns,
                    std::function<std::vector<Value>(std::size_t, const R&)> values,
                    const nlohmann::json& fingerprint, const SensitivityRunOptions& opt,
                    const std::string& label, std::vector<std::optional<R>>& stored,
                    SensitivityOutcome& out, std::size_t batch) {
  EngineRun er = engine_options(opt, label, study.size);
  er.eo.batch = batch;
  if (opt.out_dir.empty()) {  // no directory (a library caller computing only): no store
    const EngineOutcome eo = run_study(study, stored, er.eo);
    out.runs = eo.computed;
    return eo.complete;
  }
  StoreSpec<R> spec;
  spec.dir = opt.out_dir;
  spec.study = "sensitivity";
  spec.fingerprint = fingerprint;
  spec.shard = opt.shard;
  spec.columns = columns;
  spec.values = std::move(values);
  spec.notice = [](const std::string& s) { std::cerr << s << "\n"; };
  const StoredOutcome so = run_stored_study(study, spec, stored, er.eo);
  out.runs = so.computed;
  out.resumed = so.resumed;
  if (opt.shard.active()) {
    out.sharded = true;
    out.notice = shard_notice(opt.out_dir, opt.shard, so);
    return false;
  }
  return so.complete;
}

}  // namespace auvdx::studies::sens_detail
