#pragma once
// Shared by the reproduce suites: a fresh temporary output directory per test and the
// attribute values an HTML report references.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

namespace reproduce_test {

namespace fs = std::filesystem;

inline fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("auvdx-test-repro-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  return d;
}

inline std::vector<std::string> html_refs(const std::string& html) {
  // Every src="…" and href="…" attribute value (no std::regex: GCC 12 warns inside it at -O2
  // with the sanitizers).
  std::vector<std::string> refs;
  for (const std::string attr : {"src=\"", "href=\""}) {
    for (std::size_t at = html.find(attr); at != std::string::npos; at = html.find(attr, at)) {
      at += attr.size();
      const std::size_t end = html.find('"', at);
      if (end == std::string::npos) break;
      refs.push_back(html.substr(at, end - at));
    }
  }
  return refs;
}

}  // namespace reproduce_test
