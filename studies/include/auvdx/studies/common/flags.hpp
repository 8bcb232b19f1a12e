#pragma once
/// \file flags.hpp
/// Command-line values checked as they are read, before any subcommand runs: an empty value
/// (`--zg ''`, `--zg=`, what an unset shell variable gives) is refused instead of meaning
/// "not given", and an integer flag takes a plain decimal integer that fits its type
/// (CLI11 alone reads "010" as octal, "0x10" as hex and an empty value as 0). Every refusal
/// is an InputError naming the flag.
#include <CLI/CLI.hpp>
#include <limits>

namespace auvdx::studies {

/// Makes the integer option `opt` accept only a decimal integer in [lo, hi] (an optional '-',
/// digits, leading zeros ignored); anything else (an exponent, a fraction, a value beyond the
/// type) is refused with InputError(flag, key, "'TEXT' is not an integer in [lo, hi]; …").
CLI::Option* integer_in(CLI::Option* opt, long long lo, long long hi);

/// integer_in up to the largest value of the option's type T (--jobs is an int, --samples a
/// long): a value that does not fit T is refused by name rather than wrapped or misread.
template <class T>
CLI::Option* integer_flag(CLI::Option* opt, long long lo) {
  return integer_in(opt, lo, static_cast<long long>(std::numeric_limits<T>::max()));
}

/// InputError(FLAG, key, "is empty (…); allowed: WHAT FLAG TAKES") for the first empty value
/// of the command line: an empty argument after an option of `app`'s subcommand, or an
/// empty `--flag=`. Nothing of auvdx takes an empty value, so none is read as "not given".
void refuse_empty_values(const CLI::App& app, int argc, char** argv);

}  // namespace auvdx::studies
