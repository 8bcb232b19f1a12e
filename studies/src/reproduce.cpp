// Reproduction of Herman (2024), Table 2: paper values, the ten runs (five cases, limits on
// and off), the comparison rows, the verdicts and the report files.
#include "auvdx/studies/reproduce.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/progress.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Index names and labels

const std::vector<std::string>& table2_index_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const char* stat : {"MIAE_", "mean_", "std_"}) {
      for (const char* e : kErrorNames) v.push_back(std::string(stat) + e);
    }
    for (const char* t : kTauNames) v.push_back(std::string("MIAC_") + t);
    v.insert(v.end(), {"RMS_e_L", "RMS_e_A", "mean_K"});
    return v;
  }();
  return names;
}

std::string table2_index_label(const std::string& index) {
  static const std::map<std::string, std::pair<std::string, std::string>> sym{
      {"x_e", {"x_e", "m"}},       {"y_e", {"y_e", "m"}},     {"z_e", {"z_e", "m"}},
      {"theta_e", {"θ_e", "rad"}}, {"psi_e", {"ψ_e", "rad"}}, {"tau_u", {"τ_u", "N"}},
      {"tau_q", {"τ_q", "N·m"}},   {"tau_r", {"τ_r", "N·m"}}};
  if (index == "RMS_e_L") return "RMS ‖e_L‖ [m]";
  if (index == "RMS_e_A") return "RMS ‖e_A‖ [rad]";
  if (index == "mean_K") return "mean K [J]";
  const auto us = index.find('_');
  if (us != std::string::npos) {
    const auto it = sym.find(index.substr(us + 1));
    if (it != sym.end()) {
      return index.substr(0, us) + " " + it->second.first + " [" + it->second.second + "]";
    }
  }
  return index;
}

// ---------------------------------------------------------------------------------------------
// The paper's table

const PaperCase* PaperTable::find(const std::string& id) const {
  for (const PaperCase& c : cases) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

namespace {

std::string joined(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

std::string scalar_string(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n || !n.IsScalar()) throw InputError(file, key, "missing or not a string");
  return n.as<std::string>();
}

}  // namespace

PaperTable parse_paper_table(const std::string& yaml_text, const std::string& name,
                             const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(name, "", std::string("malformed YAML: ") + e.what());
  }
  if (!root.IsMap()) throw InputError(name, "", "expected a mapping with 'source' and 'cases'");
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (k != "source" && k != "cases")
      throw InputError(name, k, "unknown key; allowed: source, cases");
  }
  PaperTable t;
  t.file = name;
  t.source = root["source"] ? scalar_string(root["source"], name, "source") : "";
  const YAML::Node cases = root["cases"];
  if (!cases || !cases.IsSequence() || cases.size() == 0)
    throw InputError(name, "cases", "missing or empty; allowed: a list of cases");
  const std::vector<std::string>& names = table2_index_names();
  const std::set<std::string> known(names.begin(), names.end());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const YAML::Node c = cases[i];
    const std::string at = "cases[" + std::to_string(i) + "]";
    if (!c.IsMap())
      throw InputError(name, at, "expected a mapping with id, label, scenario, values");
    for (const auto& kv : c) {
      const std::string k = kv.first.as<std::string>();
      if (k != "id" && k != "label" && k != "scenario" && k != "values")
        throw InputError(name, at + "." + k, "unknown key; allowed: id, label, scenario, values");
    }
    PaperCase pc;
    pc.id = scalar_string(c["id"], name, at + ".id");
    if (t.find(pc.id)) throw InputError(name, at + ".id", "duplicate case id '" + pc.id + "'");
    pc.label = c["label"] ? scalar_string(c["label"], name, at + ".label") : pc.id;
    const std::string sc = scalar_string(c["scenario"], name, at + ".scenario");
    pc.scenario_file = fs::path(sc).is_absolute() ? sc : (fs::path(base_dir) / sc).string();
    const YAML::Node vals = c["values"];
    if (!vals || !vals.IsMap())
      throw InputError(name, at + ".values", "missing; allowed: a mapping index → value");
    for (const auto& kv : vals) {
      const std::string k = kv.first.as<std::string>();
      const std::string key = at + ".values." + k;
      if (!known.count(k)) throw InputError(name, key, "unknown index; allowed: " + joined(names));
      double x = 0;
      try {
        x = kv.second.as<double>();
      } catch (const YAML::Exception&) {
        throw InputError(name, key, "not a number");
      }
      if (!std::isfinite(x)) throw InputError(name, key, "not finite; allowed: a finite number");
      pc.values[k] = x;
    }
    for (const std::string& n : names) {
      if (!pc.values.count(n))
        throw InputError(name, at + ".values." + n, "missing; every Table 2 index is required");
    }
    t.cases.push_back(std::move(pc));
  }
  return t;
}

PaperTable load_paper_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the paper's table file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_paper_table(ss.str(), path, fs::path(path).parent_path().string());
}

// ---------------------------------------------------------------------------------------------
// Comparison and verdicts

RunSummary summarize_run(const RunResult& r) {
  RunSummary s;
  s.diverged = r.status.diverged;
  s.diverged_at_s = r.status.diverged_at_s;
  s.reason = r.status.reason;
  s.end_time_s = r.status.end_time_s;
  for (const auto& [k, v] : r.indices.named()) s.indices[k] = v;
  s.t_s.reserve(r.timeseries.size());
  s.e_L_m.reserve(r.timeseries.size());
  for (const Sample<double>& x : r.timeseries) {
    s.t_s.push_back(x.t);
    s.e_L_m.push_back(
        std::sqrt(x.error[0] * x.error[0] + x.error[1] * x.error[1] + x.error[2] * x.error[2]));
  }
  return s;
}

namespace {

double index_of(const RunSummary& s, const std::string& k) {
  const auto it = s.indices.find(k);
  return it == s.indices.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
}

double ratio_of(double auvdx, double paper) {
  return paper == 0 ? std::numeric_limits<double>::quiet_NaN() : auvdx / paper;
}

std::string status_text(const RunSummary& s) {
  if (!s.diverged) return "ok";
  std::ostringstream os;
  os << "diverged at " << fmt_num(s.diverged_at_s) << " s (" << s.reason << ")";
  return os.str();
}

std::vector<Deviation> deviations(const PaperCase& p, const RunSummary& s, double tol) {
  std::vector<Deviation> out;
  for (const std::string& k : table2_index_names()) {
    const double pv = p.values.at(k), av = index_of(s, k);
    if (!std::isfinite(av) || differs(pv, av, tol)) out.push_back({k, pv, av, ratio_of(av, pv)});
  }
  return out;
}

std::string fmt_ratio(double r) {
  if (!std::isfinite(r)) return "—";
  std::ostringstream os;
  os << std::fixed << std::setprecision(std::abs(r) >= 100 ? 0 : 2) << r;
  return os.str();
}

std::string fmt_pct(double tol) {
  std::ostringstream os;
  os << tol * 100 << " %";
  return os.str();
}

}  // namespace

bool differs(double paper, double auvdx, double tolerance) {
  if (!std::isfinite(auvdx)) return true;
  if (paper == 0) return auvdx != 0;
  return std::abs(auvdx - paper) > tolerance * std::abs(paper);
}

std::string VerdictRules::describe() const {
  std::ostringstream os;
  os << "An index differs from the paper when |auvdx − paper| > " << fmt_pct(tolerance)
     << " of |paper|. The trajectory is lost with limits on when the limits-on run diverges, or "
        "when its RMS ‖e_L‖ exceeds "
     << lost_rms_factor
     << " × that of the limits-off run; it is lost at the divergence time, or at the first t "
        "where ‖e_L(t)‖ with limits on exceeds "
     << lost_error_factor << " × the largest ‖e_L‖ of the limits-off run.";
  return os.str();
}

std::vector<ComparisonRow> comparison_rows(const PaperTable& paper,
                                           const std::vector<CaseResult>& results) {
  std::vector<ComparisonRow> rows;
  for (const CaseResult& c : results) {
    const PaperCase* p = paper.find(c.id);
    if (!p) throw InputError(paper.file, "cases", "no paper values for case '" + c.id + "'");
    for (const auto* run : {&c.limits_on, &c.limits_off}) {
      const std::string lim = run == &c.limits_on ? "on" : "off";
      for (const std::string& k : table2_index_names()) {
        const double pv = p->values.at(k), av = index_of(*run, k);
        rows.push_back({c.id, lim, k, pv, av, ratio_of(av, pv)});
      }
    }
  }
  return rows;
}

CaseVerdict case_verdict(const PaperCase& paper, const CaseResult& c, const VerdictRules& rules) {
  CaseVerdict v;
  v.id = c.id;
  v.label = c.label.empty() ? paper.label : c.label;
  v.status_on = status_text(c.limits_on);
  v.status_off = status_text(c.limits_off);
  for (int i = 0; i < 3; ++i) {
    const std::string k = std::string("saturated_s_") + kTauNames[i];
    const double on = index_of(c.limits_on, k), off = index_of(c.limits_off, k);
    v.saturated_on_s[i] = std::isfinite(on) ? on : 0.0;
    v.saturated_off_s[i] = std::isfinite(off) ? off : 0.0;
  }
  // Lost with limits on (rule in VerdictRules).
  const double rms_on = index_of(c.limits_on, "RMS_e_L"),
               rms_off = index_of(c.limits_off, "RMS_e_L");
  if (c.limits_on.diverged) {
    v.lost_with_limits = true;
    v.lost_at_s = c.limits_on.diverged_at_s;
    v.lost_because = "the limits-on run diverged (" + c.limits_on.reason + ")";
  } else if (std::isfinite(rms_on) && std::isfinite(rms_off) &&
             rms_on > rules.lost_rms_factor * rms_off) {
    v.lost_with_limits = true;
    std::ostringstream os;
    os << "RMS ‖e_L‖ " << fmt_num(rms_on) << " m with limits on vs " << fmt_num(rms_off)
       << " m off (× " << fmt_ratio(rms_on / rms_off) << " > " << rules.lost_rms_factor << ")";
    v.lost_because = os.str();
    if (!c.limits_off.e_L_m.empty() && !c.limits_on.e_L_m.empty()) {
      const double peak_off =
          *std::max_element(c.limits_off.e_L_m.begin(), c.limits_off.e_L_m.end());
      for (std::size_t k = 0; k < c.limits_on.e_L_m.size(); ++k) {
        if (c.limits_on.e_L_m[k] > rules.lost_error_factor * peak_off) {
          v.lost_at_s = c.limits_on.t_s[k];
          break;
        }
      }
    }
  }
  v.deviations_on = deviations(paper, c.limits_on, rules.tolerance);
  v.deviations_off = deviations(paper, c.limits_off, rules.tolerance);
  v.compared = static_cast<int>(table2_index_names().size());
  v.within_tolerance = v.deviations_on.empty() && !c.limits_on.diverged;

  std::ostringstream os;
  os << v.label << " — limits on: " << v.status_on << "; limits off: " << v.status_off << ". ";
  os << "Seconds saturated with limits on: τ_u " << fmt_num(v.saturated_on_s[0]) << ", τ_q "
     << fmt_num(v.saturated_on_s[1]) << ", τ_r " << fmt_num(v.saturated_on_s[2]) << ". ";
  if (v.lost_with_limits) {
    os << "The trajectory is LOST with limits on";
    if (v.lost_at_s) os << " at t = " << fmt_num(*v.lost_at_s) << " s";
    os << ": " << v.lost_because << ". ";
  } else if (std::isfinite(rms_on) && std::isfinite(rms_off) && rms_off > 0) {
    os << "The trajectory is kept with limits on (RMS ‖e_L‖ " << fmt_num(rms_on) << " m on vs "
       << fmt_num(rms_off) << " m off). ";
  }
  const int n = v.compared;
  os << (n - static_cast<int>(v.deviations_on.size())) << " of " << n << " indices within "
     << fmt_pct(rules.tolerance) << " of the paper with limits on, "
     << (n - static_cast<int>(v.deviations_off.size())) << " of " << n << " with limits off.";
  if (v.within_tolerance) {
    os << " Every index agrees with the paper within the tolerance.";
  } else if (!v.deviations_on.empty()) {
    std::vector<std::string> names;
    for (const Deviation& d : v.deviations_on)
      names.push_back(table2_index_label(d.index) + " × " + fmt_ratio(d.ratio));
    os << " Differing by more (limits on, auvdx/paper): " << joined(names) << ".";
  }
  v.text = os.str();
  return v;
}

std::vector<Claim> paper_claims(const PaperTable& paper, const std::vector<CaseResult>& results) {
  auto find_result = [&](const std::string& id) -> const CaseResult* {
    for (const CaseResult& c : results) {
      if (c.id == id) return &c;
    }
    return nullptr;
  };
  struct Pair {
    const char *qv, *cl, *what;
  };
  const Pair pairs[] = {{"qv-linear", "cl-linear", "linear trajectory"},
                        {"qv-complex-1", "cl-complex-1", "complex trajectory (1)"}};
  std::vector<Claim> out;
  for (const Pair& pr : pairs) {
    const CaseResult* q = find_result(pr.qv);
    const CaseResult* c = find_result(pr.cl);
    const PaperCase* pq = paper.find(pr.qv);
    const PaperCase* pc = paper.find(pr.cl);
    if (!q || !c || !pq || !pc) continue;
    for (const char* e : {"y_e", "z_e"}) {
      const std::string idx = std::string("MIAE_") + e;
      for (const char* lim : {"on", "off"}) {
        const bool on = std::string(lim) == "on";
        Claim cl;
        cl.qv_id = pr.qv;
        cl.cl_id = pr.cl;
        cl.index = idx;
        cl.limits = lim;
        cl.qv = index_of(on ? q->limits_on : q->limits_off, idx);
        cl.cl = index_of(on ? c->limits_on : c->limits_off, idx);
        cl.holds = cl.qv < cl.cl;
        cl.holds_in_paper = pq->values.at(idx) < pc->values.at(idx);
        cl.text = std::string("QV's MIAE ") + e + " below CL's on the " + pr.what + " (limits " +
                  lim + ")";
        out.push_back(cl);
      }
    }
  }
  return out;
}

void evaluate(Reproduction& r) {
  r.rows = comparison_rows(r.paper, r.cases);
  r.verdicts.clear();
  for (const CaseResult& c : r.cases)
    r.verdicts.push_back(case_verdict(*r.paper.find(c.id), c, r.rules));
  r.claims = paper_claims(r.paper, r.cases);
}

// ---------------------------------------------------------------------------------------------
// Tables

std::string table2_csv(const std::vector<ComparisonRow>& rows) {
  std::ostringstream os;
  os << std::setprecision(10);
  os << "case,limits,index,paper,auvdx,ratio\n";
  for (const ComparisonRow& r : rows) {
    os << r.case_id << ',' << r.limits << ',' << r.index << ',' << r.paper << ',';
    if (std::isfinite(r.auvdx)) os << r.auvdx;
    os << ',';
    if (std::isfinite(r.ratio)) os << r.ratio;
    os << '\n';
  }
  return os.str();
}

namespace {

const ComparisonRow* find_row(const Reproduction& r, const std::string& id, const std::string& lim,
                              const std::string& idx) {
  for (const ComparisonRow& row : r.rows) {
    if (row.case_id == id && row.limits == lim && row.index == idx) return &row;
  }
  return nullptr;
}

std::string pad(const std::string& s, std::size_t w, bool left = false) {
  // Width in code points (the labels contain Greek letters and ‖).
  std::size_t cps = 0;
  for (unsigned char ch : s) cps += (ch & 0xC0) != 0x80;
  if (cps >= w) return s;
  const std::string sp(w - cps, ' ');
  return left ? s + sp : sp + s;
}

std::string claims_lines(const Reproduction& r, bool markdown) {
  std::ostringstream os;
  for (const Claim& c : r.claims) {
    os << (markdown ? "- " : "  ") << c.text << ": " << (c.holds ? "holds" : "does NOT hold")
       << " (QV " << fmt_num(c.qv) << " vs CL " << fmt_num(c.cl)
       << " m; paper: " << (c.holds_in_paper ? "holds" : "does not hold") << ")\n";
  }
  return os.str();
}

}  // namespace

std::string table2_text(const Reproduction& r) {
  std::ostringstream os;
  constexpr std::size_t kLab = 17, kW = 9;
  if (!r.reading.empty()) os << "reading changed from the bundled scenarios: " << r.reading << "\n";
  os << pad("", kLab, true);
  for (const CaseResult& c : r.cases) os << " | " << pad(c.label, 4 * kW, true);
  os << "\n" << pad("index", kLab, true);
  for (std::size_t i = 0; i < r.cases.size(); ++i) {
    os << " | " << pad("paper", kW) << pad("on", kW) << pad("off", kW) << pad("on/pap", kW);
  }
  os << "\n";
  for (const std::string& k : table2_index_names()) {
    os << pad(table2_index_label(k), kLab, true);
    for (const CaseResult& c : r.cases) {
      const ComparisonRow* on = find_row(r, c.id, "on", k);
      const ComparisonRow* off = find_row(r, c.id, "off", k);
      os << " | " << pad(fmt_num(on->paper), kW) << pad(fmt_num(on->auvdx), kW)
         << pad(fmt_num(off->auvdx), kW)
         << pad(fmt_ratio(on->ratio) +
                    (differs(on->paper, on->auvdx, r.rules.tolerance) ? "*" : " "),
                kW);
    }
    os << "\n";
  }
  os << "(* = limits-on value differs from the paper by more than " << fmt_pct(r.rules.tolerance)
     << ")\n";
  for (const CaseVerdict& v : r.verdicts) {
    os << "  " << v.label << ": limits on " << v.status_on << ", off " << v.status_off;
    if (v.lost_with_limits) {
      os << "; trajectory LOST with limits on";
      if (v.lost_at_s) os << " at t = " << fmt_num(*v.lost_at_s) << " s";
    }
    os << "\n";
  }
  os << claims_lines(r, false);
  return os.str();
}

std::string table2_markdown(const Reproduction& r) {
  std::ostringstream os;
  os << "Table 2 of Herman (2024) beside auvdx: for each case the paper's value, auvdx with the "
        "actuator limits on (as in the paper) and off; in parentheses auvdx/paper. **Bold**: "
        "differs from the paper by more than "
     << fmt_pct(r.rules.tolerance) << ".\n\n";
  if (!r.reading.empty())
    os << "**Reading changed from the bundled scenarios:** " << r.reading << ".\n\n";
  os << "| index |";
  for (const CaseResult& c : r.cases) os << " " << c.label << " paper | on | off |";
  os << "\n|---|";
  for (std::size_t i = 0; i < r.cases.size(); ++i) os << "---:|---:|---:|";
  os << "\n";
  for (const std::string& k : table2_index_names()) {
    os << "| " << table2_index_label(k) << " |";
    for (const CaseResult& c : r.cases) {
      os << " " << fmt_num(find_row(r, c.id, "on", k)->paper) << " |";
      for (const char* lim : {"on", "off"}) {
        const ComparisonRow* row = find_row(r, c.id, lim, k);
        const bool d = differs(row->paper, row->auvdx, r.rules.tolerance);
        const std::string cell = fmt_num(row->auvdx) + " (" + fmt_ratio(row->ratio) + ")";
        os << " " << (d ? "**" + cell + "**" : cell) << " |";
      }
    }
    os << "\n";
  }
  os << "\n";
  for (const CaseVerdict& v : r.verdicts) {
    os << "- **" << v.label << "**: limits on " << v.status_on << ", off " << v.status_off;
    if (v.lost_with_limits) {
      os << "; trajectory lost with limits on";
      if (v.lost_at_s) os << " at t = " << fmt_num(*v.lost_at_s) << " s";
    }
    os << "; saturated (limits on) τ_u " << fmt_num(v.saturated_on_s[0]) << " s, τ_q "
       << fmt_num(v.saturated_on_s[1]) << " s, τ_r " << fmt_num(v.saturated_on_s[2]) << " s\n";
  }
  os << claims_lines(r, true);
  os << "\n" << r.rules.describe() << "\n";
  return os.str();
}

std::string report_html(const Reproduction& r, const std::string& figure_dir) {
  const double tol = r.rules.tolerance;
  std::ostringstream os;
  os << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
        "<title>auvdx reproduce: Table 2 of Herman (2024)</title>\n<style>\n"
        "body{font-family:sans-serif;margin:1.5em;max-width:1500px}\n"
        "table{border-collapse:collapse;font-size:12px}\n"
        "td,th{border:1px solid #ccc;padding:2px 5px;text-align:right}\n"
        "th{background:#f0f0f0} td.l{text-align:left}\n"
        "td.dev{background:#fde2e2;font-weight:bold} .lost{color:#b00000;font-weight:bold}\n"
        ".ok{color:#006000} "
        "figure{display:inline-block;margin:6px;width:440px;vertical-align:top}\n"
        "figure img{width:100%;border:1px solid #ddd} figcaption{font-size:12px}\n"
        ".scroll{overflow-x:auto}\n</style></head><body>\n";
  os << "<h1>Table 2 of Herman (2024) reproduced by auvdx</h1>\n";
  os << "<p>Source of the paper's values: " << html_escape(r.paper.source) << " ("
     << html_escape(r.paper.file)
     << "). Every case was run as the paper states it (actuator "
        "limits |τ_u| ≤ 1400 N, |τ_q| ≤ 1768 N·m, |τ_r| ≤ 350 N·m on) and with the limits off. "
        "Every verdict on this page is computed from the numbers.</p>\n";
  if (!r.reading.empty())
    os << "<p><b>Reading changed from the bundled scenarios:</b> " << html_escape(r.reading)
       << ".</p>\n";
  os << "<p><b>Rules.</b> " << html_escape(r.rules.describe()) << "</p>\n";

  os << "<h2>Table 2</h2>\n<div class=\"scroll\"><table>\n<tr><th rowspan=\"2\">index</th>";
  for (const CaseResult& c : r.cases) os << "<th colspan=\"4\">" << html_escape(c.label) << "</th>";
  os << "</tr>\n<tr>";
  for (std::size_t i = 0; i < r.cases.size(); ++i)
    os << "<th>paper</th><th>limits on</th><th>limits off</th><th>on / paper</th>";
  os << "</tr>\n";
  for (const std::string& k : table2_index_names()) {
    os << "<tr><td class=\"l\">" << html_escape(table2_index_label(k)) << "</td>";
    for (const CaseResult& c : r.cases) {
      const ComparisonRow* on = find_row(r, c.id, "on", k);
      const ComparisonRow* off = find_row(r, c.id, "off", k);
      auto cell = [&](const ComparisonRow* row) {
        const bool d = differs(row->paper, row->auvdx, tol);
        return std::string(d ? "<td class=\"dev\">" : "<td>") + fmt_num(row->auvdx) + "</td>";
      };
      os << "<td>" << fmt_num(on->paper) << "</td>" << cell(on) << cell(off) << "<td>"
         << fmt_ratio(on->ratio) << "</td>";
    }
    os << "</tr>\n";
  }
  os << "</table></div>\n<p>Shaded: differs from the paper by more than " << fmt_pct(tol)
     << ".</p>\n";

  os << "<h2>The paper's QV vs CL claims (§4.4)</h2>\n<ul>\n";
  for (const Claim& c : r.claims) {
    os << "<li>" << html_escape(c.text) << ": <span class=\"" << (c.holds ? "ok" : "lost") << "\">"
       << (c.holds ? "holds" : "does not hold") << "</span> (QV " << fmt_num(c.qv) << " m vs CL "
       << fmt_num(c.cl) << " m; in the paper it " << (c.holds_in_paper ? "holds" : "does not hold")
       << ")</li>\n";
  }
  os << "</ul>\n";

  os << "<h2>Verdict per case</h2>\n";
  if (!r.figures_note.empty())
    os << "<p><i>Figures: " << html_escape(r.figures_note) << "</i></p>\n";
  for (const CaseVerdict& v : r.verdicts) {
    os << "<h3 id=\"" << html_escape(v.id) << "\">" << html_escape(v.label) << "</h3>\n<p>";
    os << "Status: limits on <b>" << html_escape(v.status_on) << "</b>, limits off <b>"
       << html_escape(v.status_off) << "</b>. ";
    if (v.lost_with_limits) {
      os << "<span class=\"lost\">Trajectory lost with limits on";
      if (v.lost_at_s) os << " at t = " << fmt_num(*v.lost_at_s) << " s";
      os << "</span> (" << html_escape(v.lost_because) << "). ";
    } else {
      os << "<span class=\"ok\">Trajectory kept with limits on.</span> ";
    }
    os << (v.within_tolerance ? "<span class=\"ok\">All indices within tolerance.</span>" : "")
       << "</p>\n<p>" << html_escape(v.text) << "</p>\n";
    os << "<table><tr><th>seconds saturated</th><th>τ_u</th><th>τ_q</th><th>τ_r</th></tr>\n";
    for (int on = 1; on >= 0; --on) {
      const auto& s = on ? v.saturated_on_s : v.saturated_off_s;
      os << "<tr><td class=\"l\">" << (on ? "limits on" : "limits off (would saturate)") << "</td>";
      for (double x : s) os << "<td>" << fmt_num(x) << "</td>";
      os << "</tr>\n";
    }
    os << "</table>\n";
    if (!v.deviations_on.empty()) {
      os << "<p>Indices differing from the paper by more than " << fmt_pct(tol) << " (limits on): ";
      std::vector<std::string> names;
      for (const Deviation& d : v.deviations_on)
        names.push_back(html_escape(table2_index_label(d.index)) + " (" + fmt_num(d.auvdx) +
                        " vs " + fmt_num(d.paper) + ")");
      os << joined(names) << ".</p>\n";
    }
    const auto it = r.figures.find(v.id);
    if (it != r.figures.end()) {
      for (const FigureFile& f : it->second) {
        const std::string base = figure_dir + "/" + v.id + "/" + f.stem;
        os << "<figure><a href=\"" << html_escape(base) << ".svg\"><img src=\"" << html_escape(base)
           << ".png\" alt=\"" << html_escape(f.caption) << "\"></a><figcaption>"
           << html_escape(f.caption)
           << " — solid: limits on, dashed: limits off.</figcaption></figure>\n";
      }
    }
  }
  os << "</body></html>\n";
  return os.str();
}

// ---------------------------------------------------------------------------------------------
// Running and writing

bool ReadingOverrides::any() const {
  return nominal_error_W || nominal_sign || bound_W || nominal_random_seed || anti_windup || limits;
}

std::string ReadingOverrides::describe() const {
  std::vector<std::string> parts;
  if (nominal_error_W) parts.push_back("nominal error W = " + fmt_num(*nominal_error_W));
  if (nominal_sign)
    parts.push_back(std::string("nominal p̂ = (1 ") + (*nominal_sign > 0 ? "+" : "−") + " W)p");
  if (nominal_random_seed)
    parts.push_back("nominal p̂ = (1 + W s_i)p, random s_i, seed " +
                    std::to_string(*nominal_random_seed));
  if (bound_W) parts.push_back("robust-term bounds p̃ = " + fmt_num(*bound_W) + "·|p̂|");
  if (anti_windup) parts.push_back("anti-windup on");
  if (limits) {
    parts.push_back("actuator limits " + fmt_num((*limits)[0]) + " N, " + fmt_num((*limits)[1]) +
                    " N·m, " + fmt_num((*limits)[2]) + " N·m");
  }
  return joined(parts, "; ");
}

void ReadingOverrides::validate() const {
  if (nominal_error_W && !(*nominal_error_W >= 0 && *nominal_error_W <= 0.95))
    throw InputError("", "--nominal-error",
                     "W = " + fmt_num(*nominal_error_W) + "; allowed: 0 ≤ W ≤ 0.95");
  if (bound_W && !(*bound_W >= 0 && *bound_W <= 10))
    throw InputError("", "--bound-W", "W_b = " + fmt_num(*bound_W) + "; allowed: 0 ≤ W_b ≤ 10");
  if (nominal_sign && *nominal_sign != 1.0 && *nominal_sign != -1.0)
    throw InputError("", "--nominal-sign",
                     "sign = " + fmt_num(*nominal_sign) + "; allowed: 1 or -1");
  if (nominal_sign && nominal_random_seed)
    throw InputError("", "--nominal-sign",
                     "the sign applies to the scale rule; allowed: "
                     "--nominal-sign or --nominal-seed, not both");
  if (limits) {
    for (double x : *limits) {
      if (!(x > 0) || !std::isfinite(x) || x > 1e8)
        throw InputError(
            "--limits", "limits",
            "limit " + fmt_num(x) + "; allowed: three finite values in (0, 1e8] (N, N·m, N·m)");
    }
  }
}

Reproduction run_reproduction(const ReproduceOptions& o) {
  o.reading.validate();
  Reproduction r;
  r.reading = o.reading.describe();
  const std::string table_file = (fs::path(o.data_dir) / "paper" / "table2.yaml").string();
  r.paper = load_paper_table(table_file);
  std::vector<const PaperCase*> selected;
  if (o.case_ids.empty()) {
    for (const PaperCase& c : r.paper.cases) selected.push_back(&c);
  } else {
    std::vector<std::string> allowed;
    for (const PaperCase& c : r.paper.cases) allowed.push_back(c.id);
    for (const std::string& id : o.case_ids) {
      const PaperCase* c = r.paper.find(id);
      if (!c)
        throw InputError(table_file, "--cases",
                         "unknown case '" + id + "'; allowed: " + joined(allowed));
      if (std::find(selected.begin(), selected.end(), c) == selected.end()) selected.push_back(c);
    }
  }
  // Runs are built serially (file loading, validation); they are evaluated as the points of
  // one study on the engine (two per case: limits on, limits off).
  std::vector<RunSpec> setups;
  for (const PaperCase* c : selected) {
    ScenarioFile sf = load_scenario(c->scenario_file);
    const ReadingOverrides& ro = o.reading;
    NominalSettings& nm = sf.nominal;
    if (ro.nominal_error_W) nm.error_W = *ro.nominal_error_W;
    if (ro.nominal_sign) {
      nm.rule = NominalSettings::Rule::kScale;
      nm.sign = *ro.nominal_sign;
    }
    if (ro.nominal_random_seed) {
      nm.rule = NominalSettings::Rule::kRandom;
      nm.seed = *ro.nominal_random_seed;
    }
    if (ro.anti_windup) sf.anti_windup = true;
    if (ro.bound_W) nm.bound_W = *ro.bound_W;
    for (bool no_limits : {false, true}) {
      RunOverrides ov;
      ov.no_limits = no_limits;
      RunSpec s = make_run(sf, ov);
      if (ro.limits) {
        VehicleParams vp = s.vehicle().params();
        vp.tau_u_limit_N = (*ro.limits)[0];
        vp.tau_q_limit_N_m = (*ro.limits)[1];
        vp.tau_r_limit_N_m = (*ro.limits)[2];
        s = s.with_vehicle(Vehicle(std::move(vp), "--limits", s.vehicle().limits_enforced()));
      }
      setups.push_back(std::move(s));
    }
  }
  std::vector<RunResult> results;
  {
    std::optional<Progress> progress;
    if (o.show_progress) progress.emplace("reproduce: runs", static_cast<long>(setups.size()));
    Study<RunResult> study;
    study.size = setups.size();
    study.evaluate = [&](std::size_t i) { return run(setups[i], o.keep_series); };
    study.on_result = [&](std::size_t, const RunResult&) {
      if (progress) progress->advance();
    };
    EngineOptions eo;
    eo.jobs = o.jobs;
    eo.stop = o.stop;
    std::vector<std::optional<RunResult>> stored;
    const EngineOutcome eout = run_study(study, stored, eo);
    if (progress) progress->finish();
    if (!eout.complete) throw std::runtime_error("reproduce interrupted; nothing was written");
    results = take_results(std::move(stored));
  }
  for (std::size_t k = 0; k < selected.size(); ++k) {
    CaseResult c;
    c.id = selected[k]->id;
    c.label = selected[k]->label;
    c.limits = setups[2 * k].vehicle().actuator_limits();
    c.limits_on = summarize_run(results[2 * k]);
    c.limits_off = summarize_run(results[2 * k + 1]);
    c.series_on = std::move(results[2 * k].timeseries);
    c.series_off = std::move(results[2 * k + 1].timeseries);
    r.cases.push_back(std::move(c));
  }
  evaluate(r);
  return r;
}

std::vector<std::string> write_reproduction(Reproduction& r, const std::string& out_dir,
                                            bool figures, int jobs) {
  ensure_output_dir(out_dir);
  std::vector<std::string> written;
  const fs::path out(out_dir);
  write_file_atomic((out / "table2.csv").string(), table2_csv(r.rows));
  written.push_back((out / "table2.csv").string());
  write_file_atomic((out / "table2.md").string(), table2_markdown(r));
  written.push_back((out / "table2.md").string());

  r.figures.clear();
  r.figures_note.clear();
  if (!figures) {
    r.figures_note = "not rendered (--no-figures)";
  } else if (!gnuplot_available()) {
    r.figures_note = "not rendered: gnuplot not found on PATH (install Debian package gnuplot-nox)";
  } else {
    // One gnuplot process per case, each in its own directory (no shared scratch files).
    std::vector<std::vector<FigureFile>> figs(r.cases.size());
    std::vector<std::string> errors(r.cases.size());
    Progress progress("reproduce: figures", static_cast<long>(r.cases.size()));
    tbb::task_arena arena(jobs > 0 ? jobs : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, r.cases.size(), [&](std::size_t i) {
        const CaseResult& c = r.cases[i];
        RunFigureInput in;
        in.title = c.label;
        in.limits = c.limits;
        in.runs = {{"limits on", &c.series_on}, {"limits off", &c.series_off}};
        figs[i] = write_run_figures(in, (out / "figures" / c.id).string(), c.id, &errors[i]);
        progress.advance();
      });
    });
    progress.finish();
    for (std::size_t i = 0; i < r.cases.size(); ++i) {
      if (!figs[i].empty()) r.figures[r.cases[i].id] = figs[i];
      if (figs[i].size() != run_figure_keys().size()) {
        r.figures_note += (r.figures_note.empty() ? "" : "; ") + r.cases[i].id + ": " +
                          (errors[i].empty() ? "some figures missing" : errors[i]);
      }
      for (const FigureFile& f : figs[i]) {
        for (const char* ext : {".svg", ".png"})
          written.push_back((out / "figures" / r.cases[i].id / (f.stem + ext)).string());
      }
    }
  }
  write_file_atomic((out / "report.html").string(), report_html(r, "figures"));
  written.push_back((out / "report.html").string());
  return written;
}

std::vector<std::string> copy_readme_assets(const Reproduction& r, const std::string& out_dir,
                                            const std::string& assets_dir) {
  ensure_output_dir(assets_dir);
  std::vector<std::string> written;
  auto copy = [&](const fs::path& from, const std::string& name) {
    std::ifstream in(from, std::ios::binary);
    if (!in) throw InputError(from.string(), "", "cannot read the generated file to copy");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string to = (fs::path(assets_dir) / name).string();
    write_file_atomic(to, ss.str());
    written.push_back(to);
  };
  copy(fs::path(out_dir) / "table2.md", "table2.md");
  const auto it = r.figures.find(kReadmeFigureCase);
  if (it != r.figures.end()) {
    for (const FigureFile& f : it->second) {
      if (f.key != kReadmeFigureKey) continue;
      for (const char* ext : {".svg", ".png"}) {
        copy(fs::path(out_dir) / "figures" / kReadmeFigureCase / (f.stem + ext),
             std::string("reproduce-") + f.stem + ext);
      }
    }
  }
  return written;
}

}  // namespace auvdx::studies
