#include "auvdx/core/yaml_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"

namespace auvdx {

struct YamlReader::Node {
  YAML::Node n;
};

namespace {
std::string type_name(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Scalar:
      return "'" + printable(n.Scalar()) + "'";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "an undefined value";
  }
}

/// A short flow-style rendering of a (key) node for messages, at most about `limit` bytes
/// (aliases may make a node cyclic or exponentially large; the budget bounds both).
void render(const YAML::Node& n, std::string& out, std::size_t limit) {
  if (out.size() >= limit) return;
  switch (n.Type()) {
    case YAML::NodeType::Scalar:
      out += printable(n.Scalar(), limit);
      return;
    case YAML::NodeType::Null:
      out += "null";
      return;
    case YAML::NodeType::Sequence: {
      out += "[";
      bool first = true;
      for (const auto& e : n) {
        if (out.size() >= limit) break;
        if (!first) out += ", ";
        first = false;
        render(e, out, limit);
      }
      out += "]";
      return;
    }
    case YAML::NodeType::Map: {
      out += "{";
      bool first = true;
      for (const auto& kv : n) {
        if (out.size() >= limit) break;
        if (!first) out += ", ";
        first = false;
        render(kv.first, out, limit);
        out += ": ";
        render(kv.second, out, limit);
      }
      out += "}";
      return;
    }
    default:
      out += "?";
  }
}

std::string render_key(const YAML::Node& n) {
  constexpr std::size_t kLimit = 40;
  std::string out;
  render(n, out, kLimit);
  if (out.size() > kLimit) {
    std::size_t cut = kLimit;
    while (cut > 0 && (static_cast<unsigned char>(out[cut]) & 0xC0u) == 0x80u) --cut;
    out.resize(cut);
    out += "…";
  }
  return out;
}

/// A file name as it may appear in a message.
void check_name(const std::string& name) {
  if (!valid_utf8(name)) {
    throw InputError(printable(name, 4096), "",
                     "the file name is not valid UTF-8; allowed: file names in UTF-8");
  }
}

/// Runs `f`, turning any exception of the YAML library into an InputError naming the file
/// and the key path (the library's own types never leave this file).
template <class F>
auto guarded(const YamlReader& r, const std::string& key, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const YAML::Exception& e) {
    r.fail(key, "could not be read (" + printable(e.what()) + ")");
  }
}
}  // namespace

namespace {
YAML::Node load_yaml_string(const std::string& text, const std::string& name);

/// Largest input file read (a vehicle, gains or scenario file is a few kB).
constexpr std::uintmax_t kMaxInputBytes = 16u << 20;

YAML::Node load_yaml_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw InputError(path, "", "file not found");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path, "", "is a directory, expected a YAML file");
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path, "",
                     "is not a regular file (a FIFO, socket or device); allowed: a YAML file");
  }
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec || size > kMaxInputBytes) {
    throw InputError(path, "",
                     "is larger than 16 MiB; allowed: a YAML input file of at most 16 MiB");
  }
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot be opened for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_yaml_string(ss.str(), path);
}

YAML::Node load_yaml_string(const std::string& text, const std::string& name) {
  try {
    YAML::Node n = YAML::Load(text);
    if (!n.IsMap()) {
      throw InputError(name, "",
                       "expected a YAML mapping of keys at the top level, got " + type_name(n));
    }
    return n;
  } catch (const YAML::Exception& e) {
    throw InputError(name, "", "is not valid YAML: " + printable(e.what()));
  }
}
}  // namespace

namespace {
std::shared_ptr<const YamlReader::Node> wrap(YAML::Node n) {
  return std::make_shared<const YamlReader::Node>(YamlReader::Node{std::move(n)});
}
}  // namespace

YamlReader YamlReader::from_file(const std::string& path) {
  check_name(path);
  return YamlReader(wrap(load_yaml_file(path)), path, "");
}

YamlReader YamlReader::from_string(const std::string& text, const std::string& name) {
  check_name(name);
  return YamlReader(wrap(load_yaml_string(text, name)), name, "");
}

YamlReader::YamlReader(std::shared_ptr<const Node> node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {
  if (!node_->n.IsMap()) fail("", "expected a mapping of keys, got " + type_name(node_->n));
  guarded(*this, "", [&] { check_keys(); });
}

void YamlReader::check_keys() const {
  std::set<std::string> seen;
  for (const auto& kv : node_->n) {
    const YAML::Node& k = kv.first;
    if (!k.IsScalar()) {
      fail(render_key(k), "is not a plain name: a key must be a plain scalar name, got " +
                              (k.IsNull() ? std::string("nothing (null)") : type_name(k)));
    }
    const std::string& s = k.Scalar();
    if (!valid_utf8(s)) {
      fail(printable(s), "is not valid UTF-8; allowed: keys and strings in UTF-8");
    }
    if (!seen.insert(s).second) {
      fail(s, "given twice; each key may appear only once in a mapping");
    }
  }
}

std::vector<std::string> YamlReader::keys() const {
  return guarded(*this, "", [&]() -> std::vector<std::string> {
    std::vector<std::string> out;
    for (const auto& kv : node_->n) out.push_back(kv.first.Scalar());
    return out;
  });
}

std::string YamlReader::key_path(const std::string& key) const {
  if (path_.empty()) return key;
  if (key.empty()) return path_;
  return path_ + "." + key;
}

void YamlReader::fail(const std::string& key, const std::string& problem) const {
  throw InputError(file_, key_path(key), problem);
}

bool YamlReader::has(const std::string& key) const {
  return guarded(*this, key, [&]() -> bool { return static_cast<bool>(node_->n[key]); });
}

void YamlReader::accept(const std::string& key) {
  read_.insert(key);
}

namespace {

/// The unit a key's name ends with ("duration_s" → "s", "X_u_Ns_per_m" → "N·s/m"); "" when
/// the name carries none.
std::string key_unit(const std::string& key) {
  static const std::pair<const char*, const char*> kUnits[] = {{"_Ns2_per_m2", "N·s²/m²"},
                                                               {"_Ns2_per_m", "N·s²/m"},
                                                               {"_Nms2", "N·m·s²"},
                                                               {"_Ns2", "N·s²"},
                                                               {"_Ns_per_m", "N·s/m"},
                                                               {"_Nms", "N·m·s"},
                                                               {"_Ns", "N·s"},
                                                               {"_kg_m2", "kg·m²"},
                                                               {"_m_s2", "m/s²"},
                                                               {"_rad_per_N_m", "rad/(N·m)"},
                                                               {"_m_per_N", "m/N"},
                                                               {"_rad_s", "rad/s"},
                                                               {"_m_s", "m/s"},
                                                               {"_N_m", "N·m"},
                                                               {"_per_s", "1/s"},
                                                               {"_kg", "kg"},
                                                               {"_rad", "rad"},
                                                               {"_N", "N"},
                                                               {"_m", "m"},
                                                               {"_s", "s"}};
  for (const auto& [suffix, unit] : kUnits) {
    const std::string sfx = suffix;
    if (key.size() > sfx.size() && key.compare(key.size() - sfx.size(), sfx.size(), sfx) == 0)
      return unit;
  }
  return "";
}

/// What a numeric key accepts: "a number in (0, 1e+06] s (the unit is part of the key name)".
std::string accepted_number(const std::string& key, double lo, double hi, bool lo_open) {
  std::string r;
  if (std::isinf(lo) && std::isinf(hi))
    r = "a finite number";
  else if (std::isinf(hi))
    r = std::string("a number ") + (lo_open ? "> " : ">= ") + fmt_value(lo);
  else if (std::isinf(lo))
    r = "a number <= " + fmt_value(hi);
  else
    r = std::string("a number in ") + (lo_open ? "(" : "[") + fmt_value(lo) + ", " + fmt_value(hi) +
        "]";
  const std::string unit = key_unit(key);
  return unit.empty() ? r : r + " " + unit + " (the unit is part of the key name)";
}

}  // namespace

double YamlReader::number(const std::string& key, double lo, double hi, std::optional<double> def) {
  return number_in(key, lo, hi, false, def);
}

double YamlReader::number_in(const std::string& key, double lo, double hi, bool lo_open,
                             std::optional<double> def) {
  return guarded(*this, key, [&]() -> double {
    read_.insert(key);
    const YAML::Node n = node_->n[key];
    if (!n) {
      if (def) return *def;
      // A unit-less spelling of this key ("mass" for "mass_kg") gets a pointed message.
      for (const auto& kv : node_->n) {
        const std::string k = kv.first.Scalar();
        if (key.rfind(k + "_", 0) == 0)
          fail(k, "has no unit; write it with its unit as '" + key + "'");
      }
      fail(key, "missing; required: " + accepted_number(key, lo, hi, lo_open));
    }
    if (!n.IsScalar()) fail(key, "expected a number, got " + type_name(n));
    double x = 0;
    try {
      x = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "expected a plain number in SI units (the unit is part of the key name), got " +
                    type_name(n));
    }
    if (!std::isfinite(x)) fail(key, "expected a finite number, got " + type_name(n));
    if (lo_open)
      check_positive(file_, key_path(key), x, hi);
    else
      check_range(file_, key_path(key), x, lo, hi);
    return x;
  });
}

double YamlReader::positive(const std::string& key, double hi, std::optional<double> def) {
  return number_in(key, 0.0, hi, true, def);
}

std::string YamlReader::string(const std::string& key, std::optional<std::string> def) {
  return guarded(*this, key, [&]() -> std::string {
    read_.insert(key);
    const YAML::Node n = node_->n[key];
    if (!n) {
      if (def) return *def;
      fail(key, "missing; required, a string");
    }
    if (!n.IsScalar()) fail(key, "expected a string, got " + type_name(n));
    if (!valid_utf8(n.Scalar())) {
      fail(key, "is not valid UTF-8; allowed: text in UTF-8 (convert the file, e.g. with iconv)");
    }
    return n.Scalar();
  });
}

std::string YamlReader::choice(const std::string& key, const std::vector<std::string>& allowed,
                               std::optional<std::string> def) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  read_.insert(key);
  if (!has(key) && !def) fail(key, "missing; required, one of: " + list);
  const std::string s = string(key, def);
  for (const auto& a : allowed) {
    if (s == a) return s;
  }
  fail(key, "'" + printable(s) + "' is not allowed; allowed: " + list);
}

bool YamlReader::boolean(const std::string& key, std::optional<bool> def) {
  return guarded(*this, key, [&]() -> bool {
    read_.insert(key);
    const YAML::Node n = node_->n[key];
    if (!n) {
      if (def) return *def;
      fail(key, "missing; required, true or false");
    }
    if (n.IsScalar()) {
      const std::string& s = n.Scalar();
      if (s == "true" || s == "on" || s == "yes") return true;
      if (s == "false" || s == "off" || s == "no") return false;
    }
    fail(key, "expected true or false, got " + type_name(n));
  });
}

std::vector<double> YamlReader::numbers(const std::string& key, std::size_t min_size,
                                        std::size_t max_size) {
  return guarded(*this, key, [&]() -> std::vector<double> {
    read_.insert(key);
    const YAML::Node n = node_->n[key];
    const std::string want = min_size == max_size
                                 ? "a list of " + std::to_string(min_size) + " numbers"
                                 : "a list of " + std::to_string(min_size) + " to " +
                                       std::to_string(max_size) + " numbers";
    if (!n) fail(key, "missing; required, " + want);
    if (!n.IsSequence() || n.size() < min_size || n.size() > max_size) {
      fail(key, "expected " + want + ", got " + type_name(n));
    }
    std::vector<double> v;
    for (std::size_t i = 0; i < n.size(); ++i) {
      double x = 0;
      try {
        x = n[i].as<double>();
      } catch (const YAML::Exception&) {
        fail(key, "element " + std::to_string(i) + ": expected a number, got " + type_name(n[i]));
      }
      if (!std::isfinite(x)) fail(key, "element " + std::to_string(i) + " is not finite");
      v.push_back(x);
    }
    return v;
  });
}

std::vector<std::string> YamlReader::strings(const std::string& key) {
  return guarded(*this, key, [&]() -> std::vector<std::string> {
    read_.insert(key);
    const YAML::Node n = node_->n[key];
    if (!n) return {};
    if (!n.IsSequence()) fail(key, "expected a list of strings, got " + type_name(n));
    std::vector<std::string> v;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string at = "element " + std::to_string(i);
      if (!n[i].IsScalar()) fail(key, at + ": expected a string, got " + type_name(n[i]));
      if (!valid_utf8(n[i].Scalar())) fail(key, at + " is not valid UTF-8; allowed: text in UTF-8");
      v.push_back(n[i].Scalar());
    }
    return v;
  });
}

std::optional<YamlReader> YamlReader::child(const std::string& key, bool optional) {
  return guarded(*this, key, [&]() -> std::optional<YamlReader> {
    read_.insert(key);
    const YAML::Node n = node_->n[key];
    if (!n) {
      if (optional) return std::nullopt;
      fail(key, "missing; required, a mapping");
    }
    if (!n.IsMap()) fail(key, "expected a mapping of keys, got " + type_name(n));
    return YamlReader(wrap(n), file_, key_path(key));
  });
}

std::vector<YamlReader> YamlReader::children(const std::string& key, bool optional) {
  return guarded(*this, key, [&]() -> std::vector<YamlReader> {
    read_.insert(key);
    const YAML::Node n = node_->n[key];
    std::vector<YamlReader> out;
    if (!n) {
      if (optional) return out;
      fail(key, "missing; required, a list of mappings");
    }
    if (!n.IsSequence()) fail(key, "expected a list of mappings, got " + type_name(n));
    for (std::size_t i = 0; i < n.size(); ++i) {
      out.push_back(YamlReader(wrap(n[i]), file_, key_path(key) + "[" + std::to_string(i) + "]"));
    }
    return out;
  });
}

void YamlReader::finish() const {
  return guarded(*this, "", [&]() -> void {
    for (const auto& kv : node_->n) {
      const std::string k = kv.first.Scalar();
      if (read_.count(k)) continue;
      std::string allowed;
      std::string hint;
      for (const auto& a : read_) {
        allowed += (allowed.empty() ? "" : ", ") + a;
        if (a.rfind(k + "_", 0) == 0) hint = a;
      }
      if (!hint.empty()) {
        fail(k, "has no unit; write it with its unit as '" + hint + "'");
      }
      fail(k, "unknown key; allowed here: " + allowed);
    }
  });
}

}  // namespace auvdx
