#pragma once
/// \file checks.hpp
/// Input checks shared by the subcommands, run before anything is written: text that reaches
/// JSON, HTML or a file name must be valid UTF-8; numeric flags must be finite; seeds are
/// non-negative integers. Every refusal is an InputError naming the flag or file and the key.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "auvdx/core/loader.hpp"
#include "auvdx/core/run.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/common/settings.hpp"

namespace auvdx::studies {

/// InputError(source, key, "… is not valid UTF-8 (byte 0xNN at offset K); allowed: UTF-8
/// text") unless `text` is valid UTF-8.
void require_utf8(const std::string& source, const std::string& key, const std::string& text);

/// InputError(flag, key, "value V is not a finite number; allowed: …") for NaN or ±inf.
void require_finite(const std::string& flag, const std::string& key, double value,
                    const std::string& allowed);
/// The same for an optional flag (nothing to check when it was not given).
void require_finite(const std::string& flag, const std::string& key,
                    const std::optional<double>& value, const std::string& allowed);

/// Parses a seed: a decimal integer in [0, 2^64 − 1]; a sign, a fraction or anything else is
/// refused with InputError(flag, key, …).
std::uint64_t parse_seed(const std::string& flag, const std::string& key, const std::string& text);

/// Refuses settings of time_step_s (--dt) or duration_s (--duration) that would make the
/// step of `sc` longer than its duration, naming the flags typed (InputError("--dt" or
/// "--duration", …) with the file's value of the other), never the file's time_step_s.
void check_time_settings(const Scenario& sc, const ParamSettings& settings);

/// Where the parts of a run came from, for messages about the strings they carry.
struct RunSources {
  std::string scenario_flag = "--scenario";  ///< the flag naming the scenario file
  std::string vehicle_file;                  ///< the vehicle file read
  std::string gains_file;                    ///< the gains file read
};

/// Checks every string of a run that reaches summary.json (scenario file path and name,
/// vehicle name, gains name and source) is valid UTF-8, naming the file and key of each.
void require_utf8_run(const RunSpec& run, const RunSources& from);

/// make_run(file, ov) with every string of the run that reaches an output checked as UTF-8
/// (the sources named as the override flags or the scenario's files), then `settings`
/// applied (check_time_settings first).
RunSpec make_checked_run(const ScenarioFile& file, const RunOverrides& ov,
                         const ParamSettings& settings = {});

}  // namespace auvdx::studies
