// The envelope as an answer: along x_g (the first axis), the intervals where every requirement
// holds, each end located by bisection between the last passing and the first failing grid
// point, and the margin of the nominal CG to the nearest end (see sweep.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "auvdx/core/batch.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/studies/sweep.hpp"
#include "internal.hpp"

namespace auvdx::studies {

namespace {

/// An open end: the x_g that meets the requirements and the x_g that does not, on one line of
/// the grid (controller, the other axes' values).
struct Bracket {
  std::size_t interval = 0;
  bool low_end = true;
  double pass = 0, fail = 0;
};

/// The lines along x_g: for every coordinate of the other axes, the grid points p(i) of
/// x_g index i = 0..n−1.
std::vector<std::vector<std::size_t>> x_lines(const std::vector<std::size_t>& dims) {
  const std::size_t n = dims[0], rest = grid_size(dims) / n;
  std::vector<std::vector<std::size_t>> lines(rest, std::vector<std::size_t>(n));
  // With the last axis fastest, x_g index i of line l is point i · rest + l.
  for (std::size_t l = 0; l < rest; ++l)
    for (std::size_t i = 0; i < n; ++i) lines[l][i] = i * rest + l;
  return lines;
}

/// The intervals of one line from its grid mask, ends at the grid edge closed, others open.
void line_intervals(const SweepConfig& cfg, const std::vector<std::size_t>& dims,
                    std::size_t controller, const std::vector<std::size_t>& line,
                    const std::vector<char>& inside, std::vector<EnvelopeInterval>& out,
                    std::vector<Bracket>& open) {
  const std::vector<double>& xs = cfg.axes[0].values;
  const std::vector<std::size_t> coords = point_coords(dims, line[0]);
  std::vector<double> others;
  for (std::size_t k = 1; k < cfg.axes.size(); ++k) others.push_back(cfg.axes[k].values[coords[k]]);
  for (std::size_t i = 0; i < line.size();) {
    if (!inside[line[i]]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < line.size() && inside[line[j + 1]]) ++j;
    EnvelopeInterval iv;
    iv.controller = controller;
    iv.others = others;
    iv.lo = {xs[i], 0.0, i == 0 ? IntervalEnd::kGridEdge : IntervalEnd::kBisected};
    iv.hi = {xs[j], 0.0, j + 1 == line.size() ? IntervalEnd::kGridEdge : IntervalEnd::kBisected};
    if (i > 0) open.push_back({out.size(), true, xs[i], xs[i - 1]});
    if (j + 1 < line.size()) open.push_back({out.size(), false, xs[j], xs[j + 1]});
    out.push_back(std::move(iv));
    i = j + 1;
  }
}

}  // namespace

double boundary_tolerance(const SweepConfig& cfg) {
  if (cfg.boundary_tol_m) return *cfg.boundary_tol_m;
  const std::vector<double>& xs = cfg.axes[0].values;
  return xs.size() < 2 ? 0.0 : std::abs(xs[1] - xs[0]) / 10.0;
}

namespace sweep_detail {

std::vector<EnvelopeInterval> envelope_intervals(const SweepConfig& cfg, const SweepInputs& in,
                                                 const std::vector<Envelope>& env,
                                                 const ExecutionOptions& exec) {
  const std::vector<std::size_t> dims = grid_dims(cfg.axes);
  if (dims[0] < 2) return {};
  std::vector<EnvelopeInterval> out;
  std::vector<Bracket> open;
  for (std::size_t c = 0; c < cfg.controllers.size(); ++c)
    for (const std::vector<std::size_t>& line : x_lines(dims))
      line_intervals(cfg, dims, c, line, env[c].inside, out, open);
  const double tol = boundary_tolerance(cfg);
  // Rounds of bisection: every open bracket's midpoint run together (one batch of runs per
  // round through the runner, no store: these runs are few and cheap beside the grid), until
  // each bracket is no wider than the tolerance. A --retune sweep keeps the grid's brackets.
  ExecutionOptions ex = exec;
  ex.store_dir.clear();
  ex.shard = {};
  ex.max_points = -1;
  ex.show_progress = false;
  ex.on_point = nullptr;
  ex.on_record = nullptr;
  while (!cfg.retune && tol > 0) {
    std::vector<std::size_t> todo;
    for (std::size_t b = 0; b < open.size(); ++b)
      if (std::abs(open[b].pass - open[b].fail) > tol) todo.push_back(b);
    if (todo.empty() || exec.stop.stop_requested()) break;
    std::vector<double> mids;
    for (std::size_t b : todo) mids.push_back(0.5 * (open[b].pass + open[b].fail));
    StudyPlan<RunOutcome> plan;
    plan.name = "sweep-boundary";
    plan.study = point_study(todo.size(), [&](std::size_t k) {
      const EnvelopeInterval& iv = out[open[todo[k]].interval];
      std::vector<double> values{mids[k]};
      values.insert(values.end(), iv.others.begin(), iv.others.end());
      return in.binding.apply(in.base[iv.controller], values, "boundary point");
    });
    plan.batch = study_batch_size(1);
    std::vector<std::optional<RunOutcome>> res;
    run_plan(plan, ex, res);
    for (std::size_t k = 0; k < todo.size(); ++k) {
      // Stopped: this bracket stays where the last round left it (its width says so).
      if (!res[k]) continue;
      Bracket& b = open[todo[k]];
      (meets(*res[k], cfg.requirements) ? b.pass : b.fail) = mids[k];
    }
  }
  for (const Bracket& b : open) {
    IntervalEnd& e = b.low_end ? out[b.interval].lo : out[b.interval].hi;
    e.x_m = b.pass;
    e.uncertainty_m = std::abs(b.pass - b.fail);
  }
  return out;
}

std::vector<NominalMargin> nominal_margins(const SweepConfig& cfg, const SweepInputs& in,
                                           const std::vector<EnvelopeInterval>& intervals) {
  std::vector<NominalMargin> out;
  if (cfg.axes[0].values.size() < 2) return out;
  for (std::size_t k = 2; k < cfg.axes.size(); ++k)
    if (cfg.axes[k].values.size() > 1) return out;  // a margin needs one line per z_g
  for (std::size_t c = 0; c < cfg.controllers.size(); ++c) {
    NominalMargin m;
    m.controller = c;
    m.x_g_m = in.base[c].vehicle().x_g_m();
    m.z_g_m = in.base[c].vehicle().z_g_m();
    // The grid's z_g nearest to the nominal (the first of two equally near).
    const std::vector<double>& zs = cfg.axes[1].values;
    m.line_z_g_m = zs[0];
    for (double z : zs)
      if (std::abs(z - m.z_g_m) < std::abs(m.line_z_g_m - m.z_g_m)) m.line_z_g_m = z;
    double best = std::numeric_limits<double>::infinity();
    for (const EnvelopeInterval& iv : intervals) {
      if (iv.controller != c || iv.others[0] != m.line_z_g_m) continue;
      if (m.x_g_m >= iv.lo.x_m && m.x_g_m <= iv.hi.x_m) {
        m.inside = true;
        m.interval = iv;
        best = std::min(m.x_g_m - iv.lo.x_m, iv.hi.x_m - m.x_g_m);
        m.margin_m = best;
        m.at_grid_edge = (m.x_g_m - iv.lo.x_m <= iv.hi.x_m - m.x_g_m ? iv.lo : iv.hi).kind ==
                         IntervalEnd::kGridEdge;
        break;
      }
      const double d = m.x_g_m < iv.lo.x_m ? iv.lo.x_m - m.x_g_m : m.x_g_m - iv.hi.x_m;
      if (d < best) {
        best = d;
        m.margin_m = -d;
        m.interval = iv;
      }
    }
    m.found = std::isfinite(best);
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<std::string> sweep_warnings(const SweepConfig& cfg, const SweepInputs& in,
                                        const std::vector<RunOutcome>& rows) {
  std::vector<std::string> out;
  const std::size_t nc = cfg.controllers.size();
  for (std::size_t c = 0; c < nc; ++c) {
    const std::string name = to_string(cfg.controllers[c]);
    std::size_t ok = 0, infeasible = 0, saturated = 0;
    std::array<std::size_t, 3> per{};
    const RunOutcome* first_infeasible = nullptr;
    for (std::size_t row = c; row < rows.size(); row += nc) {
      const RunOutcome& r = rows[row];
      if (r.status == RunStatus::kInfeasible) {
        ++infeasible;
        if (!first_infeasible) first_infeasible = &r;
      }
      if (r.status != RunStatus::kOk) continue;
      ++ok;
      const std::vector<IndexId> sat =
          saturated_over_half(r, sweep_row_setup(cfg, in, row).scenario().duration_s);
      saturated += sat.empty() ? 0 : 1;
      for (const IndexId id : sat) ++per[index_position(id) - index_position(IndexId::kSaturatedU)];
    }
    if (infeasible == rows.size() / nc && first_infeasible)
      out.push_back("no " + name + " point could run: every one is infeasible (the first: " +
                    first_infeasible->reason + ")");
    if (saturated == 0) continue;
    std::string which;
    for (std::size_t k = 0; k < per.size(); ++k)
      if (per[k])
        (which += which.empty() ? "" : ", ") += std::to_string(per[k]) + " " + kTauNames[k];
    out.push_back(std::to_string(saturated) + " of the " + std::to_string(ok) + " " + name +
                  " runs that ended ok had an input beyond its limit for more than half the run (" +
                  which + "): their indices are those of " +
                  (in.base[c].vehicle().limits_enforced() ? "an actuator held at its limit"
                                                          : "commands no actuator could follow"));
  }
  return out;
}

}  // namespace sweep_detail

std::vector<std::string> interval_sentences(const SweepConfig& cfg, const SweepResult& r) {
  std::vector<std::string> out;
  const auto m = [](double x) { return fmt_value(x) + " m"; };
  for (const NominalMargin& n : r.margins) {
    std::string name = to_string(cfg.controllers[n.controller]);
    for (char& ch : name) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    const std::string at = " at z_g = " + m(n.line_z_g_m);
    if (!n.found) {
      out.push_back(name + " meets " + cfg.requirements.sentence() + " nowhere along x_g" + at +
                    ".");
      continue;
    }
    const EnvelopeInterval& iv = n.interval;
    const double tol = std::max(iv.lo.uncertainty_m, iv.hi.uncertainty_m);
    std::string s =
        name + " meets " + cfg.requirements.sentence() + " for x_g from " + m(iv.lo.x_m) +
        (iv.lo.kind == IntervalEnd::kGridEdge ? " (the grid's edge)" : "") + " to " + m(iv.hi.x_m) +
        (iv.hi.kind == IntervalEnd::kGridEdge ? " (the grid's edge)" : "") + at;
    if (tol > 0) s += ", its ends found to within " + m(tol);
    s += "; the nominal CG (x_g = " + m(n.x_g_m) + ", z_g = " + m(n.z_g_m) + ") ";
    if (n.inside)
      s += n.at_grid_edge ? "is at least " + m(n.margin_m) +
                                " inside it (the nearer end is the grid's edge: widen --xg to "
                                "find the boundary)."
                          : "is " + m(n.margin_m) + " inside the nearer end.";
    else
      s += "is outside it, " + m(-n.margin_m) + " from its nearer end.";
    out.push_back(s);
  }
  return out;
}

}  // namespace auvdx::studies
