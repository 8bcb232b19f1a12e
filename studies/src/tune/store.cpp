// The results store of `auvdx tune` (tune.hpp: TuneStore) and the fingerprint of a tuning's
// inputs. Records go through the one codec (RecordWriter / RecordReader, store.hpp); nothing
// read from the store is trusted before its checksum and every field are checked.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "../common/space_json.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/studies/common/run_json.hpp"
#include "auvdx/studies/tune/tune.hpp"

namespace auvdx::studies {

using nlohmann::json;

namespace {

constexpr const char* kStudy = "tune";
constexpr const char* kCostKind = "cost";
constexpr const char* kMonteCarloKind = "montecarlo";
constexpr const char* kCasesKind = "cases";

/// Numbers per case of the "indices" field: MIAE, mean, std, peak, settling time (NaN: never
/// settles) of the five errors, MIAC and saturated time of the three inputs, RMS e_L, RMS e_A,
/// mean K, samples.
constexpr std::size_t kCaseFields = 5 * 5 + 3 + 3 + 4;

void append_indices(std::vector<double>& v, const Indices& ix) {
  for (const auto* a : {&ix.miae, &ix.mean, &ix.std, &ix.peak})
    v.insert(v.end(), a->begin(), a->end());
  for (const auto& s : ix.settling_s)
    v.push_back(s ? *s : std::numeric_limits<double>::quiet_NaN());
  v.insert(v.end(), ix.miac.begin(), ix.miac.end());
  v.insert(v.end(), ix.saturated_s.begin(), ix.saturated_s.end());
  v.push_back(ix.rms_e_L);
  v.push_back(ix.rms_e_A);
  v.push_back(ix.mean_K);
  v.push_back(static_cast<double>(ix.samples));
}

Indices indices_from(const double* v) {
  Indices ix;
  for (auto* a : {&ix.miae, &ix.mean, &ix.std, &ix.peak}) {
    std::copy(v, v + 5, a->begin());
    v += 5;
  }
  for (auto& s : ix.settling_s) {
    if (!std::isnan(*v)) s = *v;
    ++v;
  }
  std::copy(v, v + 3, ix.miac.begin());
  v += 3;
  std::copy(v, v + 3, ix.saturated_s.begin());
  v += 3;
  ix.rms_e_L = v[0];
  ix.rms_e_A = v[1];
  ix.mean_K = v[2];
  if (!(v[3] >= 0 && v[3] <= 9.0e15) || v[3] != std::floor(v[3]))
    throw InputError("store record", "indices", "a sample count that is not a count");
  ix.samples = static_cast<long>(v[3]);
  return ix;
}

/// The exact bits of the values, as a map key.
std::string bits_key(const std::vector<double>& x) {
  std::string k(x.size() * sizeof(double), '\0');
  if (!x.empty()) std::memcpy(k.data(), x.data(), k.size());
  return k;
}

std::string montecarlo_key(const std::vector<double>& tuned, const std::vector<double>& start,
                           std::size_t point) {
  return bits_key(tuned) + bits_key(start) + std::to_string(point);
}

std::vector<double> joined(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> v = a;
  v.insert(v.end(), b.begin(), b.end());
  return v;
}

std::vector<Column> store_columns(const tuning::SearchSpace& sp) {
  std::vector<Column> cols{
      {"kind", ColumnType::kText}, {"cost", ColumnType::kReal}, {"sample", ColumnType::kInteger}};
  for (const tuning::ParamSpec& p : sp.free) cols.push_back({p.name, ColumnType::kReal});
  return cols;
}

std::vector<Value> store_values(const std::string& kind, std::optional<double> cost,
                                std::optional<std::size_t> sample, const std::vector<double>& x) {
  std::vector<Value> v{kind, cost ? Value(*cost) : Value(),
                       sample ? Value(static_cast<long long>(*sample)) : Value()};
  for (double xi : x) v.emplace_back(xi);
  return v;
}

json space_json(const tuning::SearchSpace& sp) {
  json j = space_fields_json(sp);
  j["draws"] = nullptr;
  if (const auto& d = sp.draws) {
    json unc = json::array();
    for (std::size_t i = 0; i < d->spec.dimension(); ++i)
      unc.push_back({{"name", d->spec.binding[i].name},
                     {"relative", d->spec.params[i].relative},
                     {"distribution", tuning::kDistNames.name(d->spec.params[i].dist.kind())},
                     {"parameters", d->spec.params[i].dist.parameters()},
                     {"probabilities", d->spec.params[i].dist.probabilities()}});
    j["draws"] = {{"count", d->count},
                  {"sampling", tuning::kSampleMethodNames.name(d->sampling)},
                  {"seed", d->seed},
                  {"uncertainty", unc}};
  }
  return j;
}

}  // namespace

json tune_fingerprint(const TuneInputs& in) {
  AUVDX_ASSERT(in.space.has_value(), "tune_fingerprint: a loaded space");
  json cases = json::array();
  for (const RunSpec& r : in.cases)
    cases.push_back({{"controller", to_string(r.controller().kind)},
                     {"scenario", scenario_json(r.scenario())},
                     {"vehicle", vehicle_json(r.vehicle())},
                     {"controller_settings", controller_json(r.controller())}});
  const tuning::TuneOptions& t = in.options;
  json mc = nullptr;
  if (in.montecarlo.samples > 0)
    mc = {{"samples", in.montecarlo.samples},
          {"sampling", tuning::kSampleMethodNames.name(in.montecarlo.sampling)},
          {"seed", in.montecarlo.seed}};
  return {{"format", "auvdx-tune-1"},
          {"cases", cases},
          {"space", space_json(*in.space)},
          {"method", t.method.spelling()},
          {"seed", t.seed},
          {"budget", t.budget},
          {"starts", t.starts},
          {"wall_s", t.max_wall_s},
          {"montecarlo", mc}};
}

TuneStore::TuneStore(const std::string& dir, const TuneInputs& in,
                     const std::function<void(const std::string&)>& notice,
                     std::vector<std::string> command)
    : n_free_(in.space->free.size()), n_cases_(in.cases.size()) {
  store_ = std::make_unique<Store>(dir,
                                   make_metadata(kStudy, command.empty() ? command_line() : command,
                                                 tune_fingerprint(in), 0, ShardSpec{}),
                                   store_columns(*in.space));
  for (const StoredRecord& r : store_->records()) {
    next_point_ = std::max(next_point_, r.point + 1);
    bool ok = r.intact;
    if (ok) {
      try {
        const RecordReader rr(r.record);
        const std::string kind = rr.text("kind");
        if (kind == kCostKind) {
          const std::vector<double> x = rr.numbers("x", n_free_);
          costs_[bits_key(x)] = rr.number("cost");
        } else if (kind == kCasesKind) {
          const std::vector<double> x = rr.numbers("x", n_free_);
          const std::vector<double> cost = rr.numbers("cost", n_cases_);
          const std::vector<double> diverged = rr.numbers("diverged", n_cases_);
          const std::vector<double> at = rr.numbers("diverged_at_s", n_cases_);
          const std::vector<double> ix = rr.numbers("indices", n_cases_ * kCaseFields);
          std::vector<tuning::CaseCost> cc(n_cases_);
          for (std::size_t c = 0; c < n_cases_; ++c) {
            if (diverged[c] != 0 && diverged[c] != 1)
              throw InputError("store record", "diverged", "expected 0 or 1");
            cc[c].cost = cost[c];
            cc[c].diverged = diverged[c] == 1;
            cc[c].diverged_at_s = at[c];
            cc[c].indices = indices_from(ix.data() + c * kCaseFields);
          }
          cases_[bits_key(x)] = std::move(cc);
        } else if (kind == kMonteCarloKind) {
          const std::vector<double> x = rr.numbers("x", 2 * n_free_);
          const long long p = rr.integer("sample");
          if (p < 0) throw InputError("store record", "sample", "a negative point");
          const std::vector<double> tuned(x.begin(), x.begin() + static_cast<long>(n_free_));
          const std::vector<double> start(x.begin() + static_cast<long>(n_free_), x.end());
          montecarlo_[montecarlo_key(tuned, start, static_cast<std::size_t>(p))] =
              decode_outcome(rr.text("outcome"));
        } else {
          throw InputError("store record", "kind", "'" + kind + "' is not a kind of tune record");
        }
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok) {
      store_->erase(r.point);
      ++dropped_;
    }
  }
  resumed_costs_ = costs_.size();
  if (dropped_ > 0 && notice) notice(dropped_notice(kStudy, *store_, dropped_));
}

TuneStore::~TuneStore() = default;

const std::string& TuneStore::path() const {
  return store_->path();
}

std::size_t TuneStore::commit(const std::vector<Value>& values, const std::string& record) {
  const std::size_t p = next_point_++;
  store_->put(p, values, record);
  return p;
}

std::optional<double> TuneStore::find(const std::vector<double>& x) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = costs_.find(bits_key(x));
  if (it == costs_.end()) return std::nullopt;
  return it->second;
}

void TuneStore::add(const std::vector<double>& x, double cost) {
  AUVDX_ASSERT(x.size() == n_free_, "TuneStore::add: one value per free parameter");
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!costs_.emplace(bits_key(x), cost).second) return;
  RecordWriter w;
  w.text("kind", kCostKind).numbers("x", x).number("cost", cost);
  commit(store_values(kCostKind, cost, std::nullopt, x), w.str());
}

std::optional<std::vector<tuning::CaseCost>> TuneStore::find_cases(
    const std::vector<double>& x) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = cases_.find(bits_key(x));
  if (it == cases_.end()) return std::nullopt;
  return it->second;
}

void TuneStore::add_cases(const std::vector<double>& x,
                          const std::vector<tuning::CaseCost>& costs) {
  AUVDX_ASSERT(x.size() == n_free_ && costs.size() == n_cases_,
               "TuneStore::add_cases: one value per free parameter, one cost per case");
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!cases_.emplace(bits_key(x), costs).second) return;
  std::vector<double> cost, diverged, at, ix;
  for (const tuning::CaseCost& c : costs) {
    cost.push_back(c.cost);
    diverged.push_back(c.diverged ? 1 : 0);
    at.push_back(c.diverged_at_s);
    append_indices(ix, c.indices);
  }
  RecordWriter w;
  w.text("kind", kCasesKind)
      .numbers("x", x)
      .numbers("cost", cost)
      .numbers("diverged", diverged)
      .numbers("diverged_at_s", at)
      .numbers("indices", ix);
  commit(store_values(kCasesKind, std::nullopt, std::nullopt, x), w.str());
}

std::vector<std::optional<RunOutcome>> TuneStore::montecarlo_rows(const std::vector<double>& tuned,
                                                                  const std::vector<double>& start,
                                                                  std::size_t points) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::optional<RunOutcome>> rows(points);
  for (std::size_t p = 0; p < points; ++p) {
    const auto it = montecarlo_.find(montecarlo_key(tuned, start, p));
    if (it != montecarlo_.end()) rows[p] = it->second;
  }
  return rows;
}

void TuneStore::add_montecarlo_row(const std::vector<double>& tuned,
                                   const std::vector<double>& start, std::size_t point,
                                   const RunOutcome& row) {
  AUVDX_ASSERT(tuned.size() == n_free_ && start.size() == n_free_,
               "TuneStore::add_montecarlo_row: one value per free parameter");
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!montecarlo_.emplace(montecarlo_key(tuned, start, point), row).second) return;
  RecordWriter w;
  w.text("kind", kMonteCarloKind)
      .numbers("x", joined(tuned, start))
      .integer("sample", static_cast<long long>(point))
      .text("outcome", encode_outcome(row));
  commit(store_values(kMonteCarloKind, std::nullopt, point, tuned), w.str());
}

std::size_t TuneStore::costs() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return costs_.size();
}

}  // namespace auvdx::studies
