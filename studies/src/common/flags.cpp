// Command-line values checked as they are read (flags.hpp).
#include "auvdx/studies/common/flags.hpp"

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <string>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"

namespace auvdx::studies {

namespace {

std::string key_of(const std::string& flag) {
  return flag.substr(
      flag.find_first_not_of('-') == std::string::npos ? flag.size() : flag.find_first_not_of('-'));
}

/// What an option takes, for the message about its empty value.
std::string accepted(const CLI::Option& o) {
  const std::string& d = o.get_description();
  if (o.get_name() == "--out" && d.find("HTML") == std::string::npos) return "a directory path";
  if (d.empty()) return "a value";
  std::string s = d.substr(0, d.find('\n'));
  if (s.size() > 1 && std::isupper(static_cast<unsigned char>(s[0])) &&
      std::islower(static_cast<unsigned char>(s[1])))
    s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

}  // namespace

CLI::Option* integer_in(CLI::Option* opt, long long lo, long long hi) {
  const std::string flag = opt->get_name();
  return opt->transform(CLI::Validator(
      [flag, lo, hi](std::string& text) {
        const std::string allowed = "an integer in [" + std::to_string(lo) + ", " +
                                    std::to_string(hi) + "] (decimal digits only)";
        std::size_t at = text.size() > 1 && text[0] == '-' ? 1 : 0;
        bool digits = at < text.size() && text.size() <= 40;
        for (std::size_t i = at; i < text.size(); ++i)
          digits = digits && text[i] >= '0' && text[i] <= '9';
        if (!digits)
          throw InputError(flag, key_of(flag),
                           "'" + printable(text) + "' is not an integer; allowed: " + allowed);
        while (at + 1 < text.size() && text[at] == '0') text.erase(at, 1);  // "010" is ten
        errno = 0;
        const long long v = std::strtoll(text.c_str(), nullptr, 10);
        if (errno == ERANGE || v < lo || v > hi)
          throw InputError(flag, key_of(flag),
                           "value " + text + " is out of range; allowed: " + allowed);
        return std::string();
      },
      ""));
}

void refuse_empty_values(const CLI::App& app, int argc, char** argv) {
  const CLI::App* sub = nullptr;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (sub == nullptr && i == 1 && !arg.empty() && arg[0] != '-') {
      for (const CLI::App* s : app.get_subcommands({}))
        if (s->get_name() == arg) sub = s;
      continue;
    }
    const std::size_t eq = arg.find('=');
    std::string flag;
    if (arg.rfind("--", 0) == 0 && eq != std::string::npos && eq + 1 == arg.size()) {
      flag = arg.substr(0, eq);
    } else if (arg.empty()) {
      flag = i > 1 ? std::string(argv[i - 1]) : std::string();
    } else {
      continue;
    }
    const CLI::Option* o = sub != nullptr && !flag.empty() && flag[0] == '-'
                               ? sub->get_option_no_throw(flag)
                               : nullptr;
    if (o != nullptr && o->get_items_expected_max() > 0)
      throw InputError(
          o->get_name(), key_of(o->get_name()),
          "is empty (an unset shell variable expands to nothing); allowed: " + accepted(*o));
    throw InputError("argument " + std::to_string(i), "",
                     "is empty (an unset shell variable expands to nothing); allowed: "
                     "a non-empty value (see 'auvdx " +
                         (sub != nullptr ? sub->get_name() + " " : std::string()) + "--help')");
  }
}

}  // namespace auvdx::studies
