#pragma once
/// \file cli.hpp
/// What the `auvdx` executable hands every subcommand: the stop token its SIGINT/SIGTERM
/// handler sets, and the exit code a subcommand reports (0 success, 1 interrupted or failed
/// run, 2 bad input). Exit codes are returned through this context, never carried by
/// exceptions; InputError (exit 2) and other exceptions (exit 1) are caught by main.
#include <cstdio>
#include <string>

#include "auvdx/core/engine.hpp"
#include "auvdx/studies/study.hpp"

namespace auvdx::studies {

struct CliContext {
  StopToken stop;
  int exit_code = 0;
  /// The process's study backend (null: threads in this process). Every study of a command
  /// passes it in EngineOptions::backend.
  Backend* backend = nullptr;
  /// Whether this process writes the command's outputs (false only on MPI ranks other than 0,
  /// which evaluate points and write nothing).
  bool writer() const { return backend == nullptr || backend->writer(); }
  /// The execution options of a command's study: `jobs` threads, this process's stop token
  /// and backend, store notices on stderr, and its store in `store_dir` ("" for none).
  ExecutionOptions execution(int jobs, const std::string& store_dir = "") const {
    ExecutionOptions e;
    e.jobs = jobs;
    e.stop = stop;
    e.backend = backend;
    e.store_dir = store_dir;
    e.notice = [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); };
    return e;
  }
};

}  // namespace auvdx::studies
