/// @file volume_grid.h
/// @brief A scalar OpenVDB grid with the rule that says which voxels are inside.
#pragma once
#include <openvdb/openvdb.h>
#include <string>
#include <vector>

namespace uos {

/// @brief Which side of the threshold is inside.
enum class InsideRule {
    Below,  ///< level sets: inside where value < threshold
    Above,  ///< fog / density: inside where value > threshold
};

/// @brief A float grid and its inside rule.
struct VolumeGrid {
    openvdb::FloatGrid::ConstPtr grid;
    float threshold = 0.0f;
    InsideRule rule = InsideRule::Below;

    bool inside(float value) const {
        return rule == InsideRule::Below ? value < threshold : value > threshold;
    }
};

/// @brief Initialise OpenVDB once (safe to call many times, from any thread).
void init_openvdb();

/// @brief The default rule for a grid: level sets are inside below 0, others above 0.5.
VolumeGrid default_volume(openvdb::FloatGrid::ConstPtr grid);

/// @brief Names and types of the grids in a .vdb file.
/// @throws uos::Error naming the file when it is missing or not a VDB file.
std::vector<std::pair<std::string, std::string>> list_vdb_grids(const std::string& path);

/// @brief Read one scalar grid from a .vdb file as a float grid.
/// @param path the .vdb file.
/// @param grid_name the grid to read; empty means the first scalar grid.
/// @throws uos::Error naming the file and grid when it is missing or not scalar.
openvdb::FloatGrid::Ptr read_vdb_grid(const std::string& path, const std::string& grid_name);

/// @brief Write @p grid (named as it is) as the only grid of the .vdb file @p path, through a
/// temporary file renamed into place: a failed write leaves an existing file as it was.
/// @throws uos::Error naming @p path when it cannot be written (see replace_output_file).
void write_vdb_grid(const std::string& path, openvdb::GridBase::ConstPtr grid);

/// @brief A float grid from a dense array indexed [i][j][k] (x fastest last: value at
/// i*ny*nz + j*nz + k), with voxel (0,0,0) centred at @p origin and cubic voxels of
/// size @p voxel_size. Values equal to @p background are left inactive.
openvdb::FloatGrid::Ptr grid_from_dense(const float* values, int nx, int ny, int nz,
                                        double voxel_size, const double origin[3],
                                        float background);

}  // namespace uos
