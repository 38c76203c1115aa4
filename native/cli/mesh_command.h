// The `uos mesh` subcommand: a sphere file's union or blobby surface as a mesh file.
#pragma once
#include <CLI/CLI.hpp>

#include <optional>
#include <string>

namespace uos::cli {

struct MeshArgs {
    std::string input, output;
    std::optional<double> blobby;
    double voxel_size = 0.0;
    double adaptivity = 0.0;
    bool quiet = false;
};

/// Adds `mesh` to @p app.
CLI::App* add_mesh_command(CLI::App& app, MeshArgs& args);

/// Runs `uos mesh`; returns the exit code.
int run_mesh(const MeshArgs& args);

}  // namespace uos::cli
