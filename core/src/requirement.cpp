// Requirements on a run's indices: the one grammar, its parser and its texts (requirement.hpp).
#include "auvdx/core/requirement.hpp"

#include <array>
#include <charconv>
#include <cmath>

#include "auvdx/core/errors.hpp"

namespace auvdx {

namespace {

struct ComparisonText {
  Comparison op;
  const char* ascii;     ///< as written: "<="
  const char* symbol;    ///< in a sentence: "≤"
  const char* negation;  ///< as written, when broken: ">"
};
// Two-character operators first, so that "<=" is not read as "<" followed by "=".
constexpr std::array<ComparisonText, 4> kComparisonText{{
    {Comparison::kAtMost, "<=", "≤", ">"},
    {Comparison::kAtLeast, ">=", "≥", "<"},
    {Comparison::kLess, "<", "<", ">="},
    {Comparison::kGreater, ">", ">", "<="},
}};

const ComparisonText& text_of(Comparison op) {
  for (const ComparisonText& c : kComparisonText)
    if (c.op == op) return c;
  AUVDX_ASSERT(false, "every comparison has a text");
  return kComparisonText[0];
}

/// The shortest decimal text that reads back to the same double.
std::string shortest(double x) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  return std::string(buf.data(), r.ptr);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

constexpr const char* kGrammar =
    "allowed: INDEX<=VALUE, INDEX<VALUE, INDEX>=VALUE or INDEX>VALUE, e.g. 'RMS_e_L<=1.2'";

bool upper(Comparison op) {
  return op == Comparison::kAtMost || op == Comparison::kLess;
}

}  // namespace

bool Requirement::holds(double x) const {
  switch (op) {
    case Comparison::kLess:
      return x < value;
    case Comparison::kAtMost:
      return x <= value;
    case Comparison::kAtLeast:
      return x >= value;
    case Comparison::kGreater:
      return x > value;
  }
  return false;
}

std::string Requirement::text(const char* gap) const {
  std::string out = index_info(index).name;
  ((((out += gap) += text_of(op).ascii) += gap) += shortest(value));
  return out;
}

std::string Requirement::sentence() const {
  const IndexInfo& i = index_info(index);
  return std::string(i.label) + " " + text_of(op).symbol + " " + fmt_value(value) + " " + i.unit;
}

std::string Requirement::broken_text() const {
  return std::string(index_info(index).name) + " " + text_of(op).negation + " " + fmt_value(value);
}

Requirement parse_requirement(std::string_view text, const std::string& source,
                              const std::string& key) {
  const std::string written(text);
  std::size_t at = std::string_view::npos;
  const ComparisonText* found = nullptr;
  for (std::size_t k = 0; k < text.size() && !found; ++k) {
    for (const ComparisonText& c : kComparisonText) {
      if (text.substr(k).starts_with(c.ascii)) {
        at = k;
        found = &c;
        break;
      }
    }
  }
  if (!found) {
    throw InputError(source, key,
                     "'" + written + "' has no comparison (<=, <, >=, >); " + kGrammar +
                         (written.find('=') != std::string::npos
                              ? " (INDEX=VALUE was the old --threshold spelling)"
                              : ""));
  }
  const std::string name(trim(text.substr(0, at)));
  const std::string_view value_text = trim(text.substr(at + std::string_view(found->ascii).size()));
  if (name.empty()) throw InputError(source, key, "'" + written + "' names no index; " + kGrammar);
  Requirement r;
  r.index = resolve_index(name, source);
  r.op = found->op;
  double v = 0;
  const char* end = value_text.data() + value_text.size();
  const auto parsed = std::from_chars(value_text.data(), end, v);
  if (value_text.empty() || parsed.ec != std::errc() || parsed.ptr != end || !std::isfinite(v)) {
    throw InputError(source, key,
                     "value '" + std::string(value_text) + "' of '" + written +
                         "' is not a finite number; " + kGrammar);
  }
  r.value = v;
  return r;
}

bool Requirements::hold(const std::array<double, kIndexCount>& values) const {
  for (const Requirement& r : all)
    if (!r.holds(values[index_position(r.index)])) return false;
  return true;
}

bool Requirements::hold(const std::vector<double>& values) const {
  for (const Requirement& r : all) {
    const std::size_t p = index_position(r.index);
    if (p >= values.size() || !r.holds(values[p])) return false;
  }
  return true;
}

std::string Requirements::text(const std::string& sep) const {
  std::string out;
  for (const Requirement& r : all) (out += out.empty() ? "" : sep) += r.text();
  return out;
}

std::string Requirements::sentence() const {
  if (all.empty()) return "no requirement";
  std::string out;
  for (std::size_t k = 0; k < all.size(); ++k)
    (out += k == 0 ? "" : k + 1 == all.size() ? " and " : ", ") += all[k].sentence();
  return out;
}

void Requirements::add(const Requirement& r, const std::string& source, const std::string& key) {
  for (const Requirement& o : all) {
    if (o.index != r.index) continue;
    if (o.op == r.op) {
      throw InputError(source, key,
                       "'" + r.text() + "' repeats the comparison of '" + o.text() +
                           "'; allowed: each index and comparison once");
    }
    if (upper(o.op) == upper(r.op)) continue;
    const Requirement& lo = upper(o.op) ? r : o;
    const Requirement& hi = upper(o.op) ? o : r;
    const bool strict = lo.op == Comparison::kGreater || hi.op == Comparison::kLess;
    if (lo.value > hi.value || (lo.value == hi.value && strict)) {
      throw InputError(source, key,
                       "'" + r.text() + "' and '" + o.text() +
                           "' cannot both hold; allowed: requirements some value meets");
    }
  }
  all.push_back(r);
}

Requirements parse_requirements(const std::vector<std::string>& texts, const std::string& source,
                                const std::string& key) {
  Requirements out;
  for (const std::string& t : texts) out.add(parse_requirement(t, source, key), source, key);
  return out;
}

DeprecatedThreshold parse_deprecated_threshold(const std::string& arg, const std::string& flag) {
  std::string as_requirement = arg;
  const std::size_t eq = arg.find('=');
  if (eq != std::string::npos && (eq == 0 || (arg[eq - 1] != '<' && arg[eq - 1] != '>')))
    as_requirement.insert(eq, 1, '<');
  DeprecatedThreshold d;
  d.requirement = parse_requirement(as_requirement, flag, "threshold");
  if (d.requirement.op != Comparison::kAtMost) {
    throw InputError(flag, "threshold",
                     "'" + arg +
                         "' is not INDEX=VALUE or INDEX<=VALUE; allowed: those two, or "
                         "--require with any comparison");
  }
  d.message = flag;
  d.message += " is deprecated and goes in the next release; write --require '";
  d.message += d.requirement.text();
  d.message += '\'';
  return d;
}

}  // namespace auvdx
