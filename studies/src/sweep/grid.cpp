// Sweep grid: ranges, axes, the requirements, grid geometry and envelopes (see sweep.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/sweep.hpp"
#include "internal.hpp"

namespace auvdx::studies {

std::string fmt_exact(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::optional<double> parse_finite(const std::string& text) {
  if (text.empty() || text.size() > 64) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

namespace {

constexpr long kMaxCount = 100000;

long parse_count(const std::string& s) {
  if (s.empty() || s.size() > 12) return -1;
  char* end = nullptr;
  const long n = std::strtol(s.c_str(), &end, 10);
  return end == s.c_str() + s.size() ? n : -1;
}

std::vector<double> evenly_spaced(double a, double b, long n) {
  std::vector<double> v(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) v[i] = a + (b - a) * static_cast<double>(i) / (n - 1);
  v.back() = b;
  return v;
}

}  // namespace

std::vector<double> parse_range(const std::string& spec, const std::string& flag,
                                const std::string& name) {
  const std::string allowed =
      "; allowed: a:b:n (n ≥ 1 evenly spaced finite values from a to b) "
      "or a";
  const std::string what = "range '" + spec + "': ";
  const std::vector<std::string> parts = split(spec, ':');
  if (parts.size() == 1) {
    const std::optional<double> a = parse_finite(parts[0]);
    if (!a)
      throw InputError(flag, name, what + "'" + parts[0] + "' is not a finite number" + allowed);
    return {*a};
  }
  if (parts.size() != 3)
    throw InputError(flag, name, what + "expected 3 fields separated by ':'" + allowed);
  const std::optional<double> a = parse_finite(parts[0]), b = parse_finite(parts[1]);
  if (!a)
    throw InputError(flag, name,
                     what + "start '" + parts[0] + "' is not a finite number" + allowed);
  if (!b)
    throw InputError(flag, name, what + "end '" + parts[1] + "' is not a finite number" + allowed);
  const long n = parse_count(parts[2]);
  if (n < 1 || n > kMaxCount) {
    throw InputError(flag, name,
                     what + "count '" + parts[2] + "' is not an integer in [1, 100000]" + allowed);
  }
  if (n == 1) {
    if (*a != *b) throw InputError(flag, name, what + "n = 1 needs a = b" + allowed);
    return {*a};
  }
  if (!(*b > *a)) throw InputError(flag, name, what + "needs a < b" + allowed);
  return evenly_spaced(*a, *b, n);
}

Parameter bind_param(const std::string& name) {
  Parameter p = resolve_parameter(name, "--param");
  if ((p.kind == ParamKind::kCgX || p.kind == ParamKind::kCgZ)) {
    throw InputError("--param", name, "the CG offset is swept with --xg and --zg, not --param");
  }
  return p;
}

namespace {

void check_axis_values(const Axis& a, const std::string& flag) {
  for (double v : a.values) {
    if (a.param.is_switch() && v != a.param.lo && v != a.param.hi) {
      throw InputError(flag, a.param.name,
                       "value " + fmt_num(v, 6) + " of range '" + a.spec +
                           "' is not a switch value; allowed: " + fmt_num(a.param.lo, 6) +
                           " (off) or " + fmt_num(a.param.hi, 6) + " (on), e.g. 0:1:2");
    }
    if (v < a.param.lo || v > a.param.hi) {
      throw InputError(flag, a.param.name,
                       "value " + fmt_num(v, 6) + " of range '" + a.spec +
                           "' is outside the allowed range [" + fmt_num(a.param.lo, 6) + ", " +
                           fmt_num(a.param.hi, 6) + "]" +
                           (a.param.unit.empty() ? "" : " " + a.param.unit));
    }
  }
}

}  // namespace

Axis parse_param_axis(const std::string& arg) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--param", eq == 0 || arg.empty() ? "NAME" : arg.substr(0, eq),
                     "'" + arg + "' is not NAME=a:b:n; allowed: NAME=a:b:n (e.g. W=0:0.4:5)");
  }
  Axis a;
  a.param = bind_param(arg.substr(0, eq));
  a.spec = arg.substr(eq + 1);
  a.values = parse_range(a.spec, "--param", a.param.name);
  check_axis_values(a, "--param");
  return a;
}

Axis make_cg_axis(const std::string& name, const std::string& spec) {
  AUVDX_ASSERT(name == "x_g" || name == "z_g", "make_cg_axis takes x_g or z_g");
  const std::string flag = name == "x_g" ? "--xg" : "--zg";
  Axis a;
  a.param = resolve_parameter(name, flag);
  a.spec = spec;
  a.values = parse_range(spec, flag, name);
  check_axis_values(a, flag);
  return a;
}

std::vector<std::size_t> grid_dims(const std::vector<Axis>& axes) {
  std::vector<std::size_t> d;
  for (const Axis& a : axes) d.push_back(a.values.size());
  return d;
}

std::size_t grid_size(const std::vector<std::size_t>& dims) {
  constexpr std::size_t kMax = std::numeric_limits<std::size_t>::max();
  std::size_t n = 1;
  for (std::size_t d : dims) {
    if (d != 0 && n > kMax / d) return kMax;
    n *= d;
  }
  return n;
}

std::vector<std::size_t> point_coords(const std::vector<std::size_t>& dims, std::size_t point) {
  std::vector<std::size_t> c(dims.size());
  for (std::size_t k = dims.size(); k-- > 0;) {
    c[k] = point % dims[k];
    point /= dims[k];
  }
  return c;
}

std::size_t point_index(const std::vector<std::size_t>& dims,
                        const std::vector<std::size_t>& coords) {
  std::size_t p = 0;
  for (std::size_t k = 0; k < dims.size(); ++k) p = p * dims[k] + coords[k];
  return p;
}

namespace {

/// True when point p (coordinates c) has an in-grid 4-neighbour that does not meet.
bool on_edge(const std::vector<std::size_t>& dims, const std::vector<char>& meets,
             std::vector<std::size_t> c) {
  for (std::size_t k = 0; k < dims.size(); ++k) {
    const std::size_t ck = c[k];
    if (ck > 0) {
      c[k] = ck - 1;
      if (!meets[point_index(dims, c)]) return true;
    }
    if (ck + 1 < dims[k]) {
      c[k] = ck + 1;
      if (!meets[point_index(dims, c)]) return true;
    }
    c[k] = ck;
  }
  return false;
}

}  // namespace

Envelope compute_envelope(const std::vector<std::size_t>& dims, const std::vector<char>& meets) {
  const std::size_t n = grid_size(dims);
  AUVDX_ASSERT(meets.size() == n, "compute_envelope: one mask entry per grid point");
  Envelope e;
  e.inside.assign(n, 0);
  e.boundary.assign(n, 0);
  for (std::size_t p = 0; p < n; ++p) {
    if (!meets[p]) continue;
    e.inside[p] = 1;
    ++e.count;
    e.boundary[p] = on_edge(dims, meets, point_coords(dims, p)) ? 1 : 0;
  }
  e.fraction = n ? static_cast<double>(e.count) / static_cast<double>(n) : 0.0;
  return e;
}

Requirements default_sweep_requirements() {
  return Requirements{{Requirement{IndexId::kRmsEL, Comparison::kAtMost, 1.5}}};
}

std::string envelope_criterion(const Requirements& r) {
  std::string out;
  for (const Requirement& q : r.all) (out += out.empty() ? "" : " and ") += q.text(" ");
  return out;
}

namespace sweep_detail {

std::vector<Envelope> sweep_envelopes(const SweepConfig& cfg, const std::vector<RunOutcome>& rows) {
  const std::vector<std::size_t> dims = grid_dims(cfg.axes);
  const std::size_t np = grid_size(dims), nc = cfg.controllers.size();
  std::vector<Envelope> env;
  for (std::size_t c = 0; c < nc; ++c) {
    std::vector<char> in(np);
    for (std::size_t p = 0; p < np; ++p) in[p] = meets(rows[p * nc + c], cfg.requirements);
    env.push_back(compute_envelope(dims, in));
  }
  return env;
}

}  // namespace sweep_detail

}  // namespace auvdx::studies
