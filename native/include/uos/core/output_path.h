/// @file output_path.h
/// @brief The checks every output file passes, and the safe replacement every writer uses.
///
/// An output path is refused (uos::Error naming it) when it is empty, when its extension is
/// not one of its kind's (the list is in the message), when it names a folder, a named pipe,
/// a socket or a block device, when the existing file is read-only, or when its folder is
/// missing or not writable. A symbolic link is followed: the file it points to is replaced and
/// the link stays. An existing character device (such as /dev/null) is written in place; it
/// needs no extension when its kind has one format (all but meshes, whose extension picks it,
/// and tables).
///
/// A file is written to a new hidden temporary file in the folder of the file it replaces,
/// named `.NAME.uos-XXXXXX.tmp`, which is then renamed over NAME: a failed or interrupted
/// write leaves an existing NAME as it was, and no other file of the user's is touched (a
/// write killed outright can leave such a temporary file behind; it is safe to delete). The
/// new file keeps the permission bits (and, where allowed, the owner and group) of the file it
/// replaces; a new file gets 0666 less the umask.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace uos {

/// @brief What an output file holds; it fixes the extensions accepted.
enum class OutputKind {
    Spheres,     ///< a sphere file: .ply
    Mesh,        ///< a triangle mesh: .obj, .off, .ply or .stl (the extension picks the format)
    PointCloud,  ///< a range scan (point-cloud PLY): .ply
    Volume,      ///< an OpenVDB file: .vdb
    Table,       ///< a CSV table: .csv or .txt
    Urdf,        ///< a robot description (URDF): .urdf
    Yaml,        ///< a YAML file (cuRobo's collision spheres): .yaml or .yml
    Mjcf,        ///< a MuJoCo model (MJCF): .xml or .mjcf
    Json,        ///< a JSON file: .json
};

/// @brief The extensions accepted for @p kind, lower case with their dot (".ply"); an
/// extension is compared without regard to case.
const std::vector<std::string>& output_extensions(OutputKind kind);

/// @brief Throw uos::Error, naming @p path and saying what is wrong, unless a @p kind file
/// can be written at @p path (the rules above). Nothing is created or changed: call it before
/// long work so that a bad path is reported at once. Every writer checks again.
void check_output_path(const std::string& path, OutputKind kind);

/// @brief Throw uos::Error when @p output is the same file as one of @p inputs (compared
/// after following links, so another spelling or a hard link counts): writing it would
/// replace what the command reads. Nothing is created or changed.
void check_output_not_input(const std::string& output, const std::vector<std::string>& inputs);

/// @brief Write @p path through a temporary file (the rules above): check_output_path, then
/// @p write(temp), which writes the whole file at the path it is given and returns false on
/// failure, then the rename. A character device is written in place (@p write gets @p path).
/// On any failure or exception the temporary file is removed and the existing file is left
/// as it was; uos::Error names @p path (exceptions from @p write propagate unchanged).
void replace_output_file(const std::string& path, OutputKind kind,
                         const std::function<bool(const std::string& temp)>& write);

}  // namespace uos
