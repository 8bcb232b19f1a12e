// A run's result as bytes and back, bit for bit (every double by its bit pattern), so the
// reproduction's runs can be evaluated in other processes (MPI ranks) and committed in the
// writer with the numbers a single process computes.
#include <bit>
#include <cstdint>

#include "auvdx/core/engine.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/studies/reproduce.hpp"

namespace auvdx::studies {

namespace {

using engine_detail::get_bytes;
using engine_detail::get_u64;
using engine_detail::put_bytes;
using engine_detail::put_u64;

struct Writer {
  std::string out;
  void d(double x) { put_u64(out, std::bit_cast<std::uint64_t>(x)); }
  void i(long x) { put_u64(out, static_cast<std::uint64_t>(x)); }
  void b(bool x) { put_u64(out, x ? 1 : 0); }
  template <std::size_t N>
  void arr(const std::array<double, N>& a) {
    for (double x : a) d(x);
  }
  template <class M>
  void mat(const M& m) {
    for (Eigen::Index k = 0; k < m.size(); ++k) d(m(k));
  }
};

struct Reader {
  const std::string& in;
  std::size_t pos = 0;
  double d() { return std::bit_cast<double>(get_u64(in, pos)); }
  long i() { return static_cast<long>(get_u64(in, pos)); }
  bool b() {
    const std::uint64_t v = get_u64(in, pos);
    AUVDX_ASSERT(v <= 1, "decode_run_result: a flag is not 0 or 1");
    return v == 1;
  }
  template <std::size_t N>
  void arr(std::array<double, N>& a) {
    for (double& x : a) x = d();
  }
  template <class M>
  void mat(M& m) {
    for (Eigen::Index k = 0; k < m.size(); ++k) m(k) = d();
  }
};

}  // namespace

std::string encode_run_result(const RunResult& r) {
  Writer w;
  w.b(r.status.diverged);
  w.d(r.status.diverged_at_s);
  put_bytes(w.out, r.status.reason);
  w.i(r.status.steps);
  w.d(r.status.end_time_s);
  const Indices& x = r.indices;
  w.arr(x.miae);
  w.arr(x.mean);
  w.arr(x.std);
  w.arr(x.peak);
  for (const std::optional<double>& s : x.settling_s) {
    w.b(s.has_value());
    w.d(s.value_or(0.0));
  }
  w.arr(x.miac);
  w.arr(x.saturated_s);
  w.d(x.rms_e_L);
  w.d(x.rms_e_A);
  w.d(x.mean_K);
  w.i(x.samples);
  put_u64(w.out, r.timeseries.size());
  for (const Sample<double>& s : r.timeseries) {
    w.d(s.t);
    w.mat(s.eta);
    w.mat(s.nu);
    w.mat(s.zeta);
    w.arr(s.error);
    for (const auto* a : {&s.mu, &s.tau_cmd, &s.tau, &s.S, &s.f_hat, &s.int_e}) w.arr(*a);
    for (bool m : s.saturated) w.b(m);
    w.d(s.kinetic_energy);
    w.mat(s.p_d);
    w.d(s.theta_d);
    w.d(s.psi_d);
  }
  return std::move(w.out);
}

RunResult decode_run_result(const std::string& bytes) {
  Reader rd{bytes};
  RunResult r;
  r.status.diverged = rd.b();
  r.status.diverged_at_s = rd.d();
  r.status.reason = get_bytes(bytes, rd.pos);
  r.status.steps = rd.i();
  r.status.end_time_s = rd.d();
  Indices& x = r.indices;
  rd.arr(x.miae);
  rd.arr(x.mean);
  rd.arr(x.std);
  rd.arr(x.peak);
  for (std::optional<double>& s : x.settling_s) {
    const bool has = rd.b();
    const double v = rd.d();
    if (has) s = v;
  }
  rd.arr(x.miac);
  rd.arr(x.saturated_s);
  x.rms_e_L = rd.d();
  x.rms_e_A = rd.d();
  x.mean_K = rd.d();
  x.samples = rd.i();
  const std::uint64_t n = get_u64(bytes, rd.pos);
  AUVDX_ASSERT(n <= (bytes.size() - rd.pos) / 8, "decode_run_result: truncated time series");
  r.timeseries.resize(n);
  for (Sample<double>& s : r.timeseries) {
    s.t = rd.d();
    rd.mat(s.eta);
    rd.mat(s.nu);
    rd.mat(s.zeta);
    rd.arr(s.error);
    for (auto* a : {&s.mu, &s.tau_cmd, &s.tau, &s.S, &s.f_hat, &s.int_e}) rd.arr(*a);
    for (bool& m : s.saturated) m = rd.b();
    s.kinetic_energy = rd.d();
    rd.mat(s.p_d);
    s.theta_d = rd.d();
    s.psi_d = rd.d();
  }
  AUVDX_ASSERT(rd.pos == bytes.size(), "decode_run_result: bytes left over");
  return r;
}

}  // namespace auvdx::studies
