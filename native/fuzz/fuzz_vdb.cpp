// libFuzzer target: the .vdb path: uos::list_vdb_grids, then uos::read_vdb_grid of the
// default grid and of each listed grid (at most 4), and what the volume route first asks of
// the grid it gets (its inside rule, active voxel count and bounds). OpenVDB itself is a
// system library without coverage instrumentation, so libFuzzer is guided only by the
// library's own code here; ASan still sees its heap through the interceptors.
#include "fuzz_common.h"
#include "uos/core/volume_grid.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    uos::init_openvdb();
    return 0;
}

namespace {

void touch(const openvdb::FloatGrid::Ptr& grid) {
    if (!grid) uos_fuzz::finding("read_vdb_grid returned a null grid");
    const uos::VolumeGrid v = uos::default_volume(grid);
    (void)v.inside(0.0f);
    (void)grid->activeVoxelCount();
    (void)grid->evalActiveVoxelBoundingBox();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const uos_fuzz::TempFile file("vdb", ".vdb");
    const std::string& path = file.write(data, size);
    std::vector<std::pair<std::string, std::string>> grids;
    try {
        grids = uos::list_vdb_grids(path);
    } catch (const uos::Error& e) {
        uos_fuzz::check_error_text(e, data, size);
        return 0;
    }
    std::vector<std::string> names{""};
    for (std::size_t k = 0; k < grids.size() && k < 4; ++k) names.push_back(grids[k].first);
    for (const std::string& name : names) {
        try {
            touch(uos::read_vdb_grid(path, name));
        } catch (const uos::Error& e) {
            uos_fuzz::check_error_text(e, data, size);
        }
    }
    return 0;
}
