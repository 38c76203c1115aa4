// The matching subcommands of the uos tool: `uos match` and `uos morph` (thesis ch. 6).
#pragma once
#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace uos::cli {

/// Options shared by match and morph.
struct MatchArgs {
    std::vector<std::string> inputs;
    std::vector<double> weights{1.0, 1.0, 1.0};
    std::string alignment = "moments";
    int iterations = 0;
    bool segmentation = false;
    // match
    std::string kind = "similarity";
    std::string pairs;
    // morph
    int frames = 0;
    std::string output;
    std::string path = "straight";
    bool ascii = false;
    bool quiet = false;
};

/// Adds `match` and `morph` to @p app; returns them (in that order).
std::pair<CLI::App*, CLI::App*> add_match_commands(CLI::App& app, MatchArgs& match, MatchArgs& morph);

/// Runs `uos match`: prints the shape distance (and the distance matrix for more than two
/// files) and the registration matrix; writes the pairs when asked. Returns the exit code.
int run_match(const MatchArgs& args);

/// Runs `uos morph`: writes one PLY per frame into the output folder.
int run_morph(const MatchArgs& args);

}  // namespace uos::cli
