// The `uos robot` subcommand: a URDF's links as conservative sphere sets within one budget.
#pragma once
#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "uos/core/progress.h"

namespace uos::cli {

struct RobotArgs {
    std::string input;
    std::vector<std::string> outputs;
    long long budget = 0;
    std::vector<std::string> link_budgets;  ///< NAME=N
    std::optional<int> resolution;
    bool quiet = false;
};

/// Adds `robot` to @p app.
CLI::App* add_robot_command(CLI::App& app, RobotArgs& args);

/// Runs `uos robot` with @p progress (stderr); returns the exit code.
int run_robot(const RobotArgs& args, const Progress& progress);

}  // namespace uos::cli
