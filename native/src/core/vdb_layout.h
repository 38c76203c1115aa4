/// @file vdb_layout.h
/// @brief The structure of a .vdb file, read with every length checked (internal to the library).
///
/// OpenVDB trusts each length and count in a file: a few damaged bytes make it allocate
/// gigabytes. This reader walks the file's header, metadata and grid descriptors itself,
/// so only checked byte ranges ever reach OpenVDB; check_vdb_tree walks the tree of a
/// float or double grid (node counts, compressed chunk sizes, blosc headers) before
/// OpenVDB reads it.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace uos {

/// @brief One grid of a .vdb file: its names and where its bytes lie (offsets in the file).
struct VdbGridLayout {
    std::string unique_name;      ///< as stored; duplicates carry a "\x1e" N suffix
    std::string name;             ///< unique_name without the suffix (GridDescriptor::gridName)
    std::string type;             ///< the grid type, without a "_HalfFloat" suffix
    std::string instance_parent;  ///< unique name of the grid whose tree it shares, or empty
    bool half_float = false;      ///< the type had the "_HalfFloat" suffix: values stored as halves
    std::uint32_t compression = 0;  ///< io::COMPRESS_* flags of its data
    std::uint64_t begin = 0;      ///< where its descriptor starts
    std::uint64_t descriptor_end = 0;
    std::uint64_t grid_pos = 0;    ///< its compression flags, metadata, transform, tree
    std::uint64_t meta_begin = 0;  ///< its metadata (the entry count)
    std::uint64_t meta_end = 0;
    std::uint64_t end = 0;
    /// Metadata entries of type "__delayedload" ([begin, end) each): OpenVDB trusts the
    /// counts inside them and only delayed loading uses them, so readers drop them.
    std::vector<std::pair<std::uint64_t, std::uint64_t>> delayed_load_meta;
};

/// @brief The checked structure of a .vdb file.
struct VdbLayout {
    std::uint32_t file_version = 0;
    std::uint64_t file_size = 0;
    std::uint64_t file_meta_begin = 0;  ///< the file-level metadata (the header ends here)
    std::uint64_t header_end = 0;       ///< where the grid count starts
    std::vector<VdbGridLayout> grids;   ///< in file order
};

/// @brief Read and check the structure of the .vdb file @p path.
/// @throws uos::Error "path: ..." naming what is wrong when a length, count or offset does
/// not fit the file, or the file is missing, not a VDB file or of an unsupported version.
VdbLayout read_vdb_layout(const std::string& path);

/// @brief Walk the transform and, unless @p g is an instance, the tree of the float or
/// double grid @p g (type "Tree_float_5_4_3" or "Tree_double_5_4_3") the way OpenVDB's
/// io::Stream reads them, checking every count and every zip or blosc chunk (its size
/// within the grid; a blosc header's sizes against the chunk and the node) so that
/// OpenVDB neither allocates what a damaged file claims nor reads past a chunk.
/// @param bytes the file's bytes [g.meta_end, g.end) (the walk only advances an offset)
/// @return the file offset where the walk ended (g.end for files OpenVDB writes)
/// @throws uos::Error "path: grid 'name': ..." naming what is wrong and where.
std::uint64_t check_vdb_tree(const std::string& path, const VdbLayout& layout,
                             const VdbGridLayout& g, const char* bytes);

}  // namespace uos
