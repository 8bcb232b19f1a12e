// The paper's Table 2 (data/paper/table2.yaml), read with the one strict YAML reader, and the
// names and labels of its 21 indices.
#include <cmath>
#include <filesystem>
#include <map>
#include <new>
#include <set>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/core/yaml_reader.hpp"
#include "auvdx/studies/common/checks.hpp"
#include "auvdx/studies/reproduce.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;

const std::vector<std::string>& table2_index_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (IndexId id : table2_indices()) v.emplace_back(index_info(id).name);
    return v;
  }();
  return names;
}

std::string table2_index_label(const std::string& index) {
  for (const IndexInfo& i : kIndexInfo) {
    if (index == i.name) return std::string(i.label) + " [" + i.unit + "]";
  }
  return index;
}

const PaperCase* PaperTable::find(const std::string& id) const {
  for (const PaperCase& c : cases) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

namespace {

/// A string field that is valid UTF-8 (it reaches HTML, Markdown and directory names).
std::string text_field(YamlReader& r, const std::string& key, std::optional<std::string> def) {
  const std::string s = r.string(key, std::move(def));
  require_utf8(r.file(), r.key_path(key), s);
  return s;
}

/// Every index of Table 2, each a finite number, nothing else.
std::map<std::string, double> read_values(YamlReader& v) {
  const std::vector<std::string>& names = table2_index_names();
  const std::set<std::string> known(names.begin(), names.end());
  std::map<std::string, double> out;
  for (const std::string& k : v.keys()) {
    if (!known.count(k)) v.fail(k, "unknown index; allowed: " + join(names));
    out[k] = v.number(k, -INFINITY, INFINITY);
  }
  for (const std::string& n : names) {
    if (!out.count(n)) v.fail(n, "missing; every Table 2 index is required");
  }
  v.finish();
  return out;
}

PaperCase read_case(YamlReader& c, const std::string& base_dir) {
  PaperCase pc;
  pc.id = text_field(c, "id", std::nullopt);
  if (pc.id.empty() || pc.id.find('/') != std::string::npos || pc.id == "." || pc.id == "..") {
    c.fail("id", "'" + pc.id +
                     "' cannot name a figure directory; allowed: a non-empty id "
                     "without '/'");
  }
  pc.label = text_field(c, "label", pc.id);
  const std::string sc = text_field(c, "scenario", std::nullopt);
  pc.scenario_file =
      fs::path(sc).is_absolute() || base_dir.empty() ? sc : (fs::path(base_dir) / sc).string();
  std::optional<YamlReader> values = c.child("values");
  pc.values = read_values(*values);
  c.finish();
  return pc;
}

PaperTable read_table(YamlReader& root, const std::string& base_dir) {
  PaperTable t;
  t.file = root.file();
  t.source = text_field(root, "source", std::string());
  std::vector<YamlReader> cases = root.children("cases");
  if (cases.empty()) root.fail("cases", "empty; allowed: a list of cases");
  for (YamlReader& c : cases) {
    PaperCase pc = read_case(c, base_dir);
    if (t.find(pc.id)) c.fail("id", "duplicate case id '" + pc.id + "'; allowed: each id once");
    t.cases.push_back(std::move(pc));
  }
  root.finish();
  return t;
}

/// Only InputError leaves the reader: anything else the YAML library throws on hostile input
/// (e.g. a key that is not a scalar) becomes one naming the file.
template <class F>
PaperTable guarded(const std::string& name, F&& read) {
  try {
    return read();
  } catch (const InputError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(name, "", std::string("cannot be read as the paper's table: ") + e.what());
  }
}

}  // namespace

PaperTable parse_paper_table(const std::string& yaml_text, const std::string& name,
                             const std::string& base_dir) {
  return guarded(name, [&] {
    YamlReader r = YamlReader::from_string(yaml_text, name);
    return read_table(r, base_dir);
  });
}

PaperTable load_paper_table(const std::string& path) {
  return guarded(path, [&] {
    YamlReader r = YamlReader::from_file(path);
    return read_table(r, fs::path(path).parent_path().string());
  });
}

}  // namespace auvdx::studies
