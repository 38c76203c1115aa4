// The `uos batch` subcommand: a launcher for the Python batch runner (native/python/uos_batch.py),
// whose tasks are the per-file conversions through the `uos` module, locally or on Dask.
#pragma once
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace uos::cli {

/// Adds `batch` to @p app: every argument after `batch` (--help too) goes to uos_batch, whose
/// argparse owns the options and their help.
CLI::App* add_batch_command(CLI::App& app);

/// Replaces this process with `python3 -m uos_batch ARGS` (PYTHONPATH: <exe dir>/../python when
/// it holds uos_batch.py, else an installed wheel's); returns an exit code only when that fails.
int run_batch(const std::vector<std::string>& args);

}  // namespace uos::cli
