/// @file version.h
/// @brief The library's version, "MAJOR.MINOR.PATCH": the one `project(... VERSION ...)` of the
/// top-level CMakeLists.txt. The CLI's --version and the module's __version__ report it; the
/// add-on's bl_info and blender_manifest.toml are checked against it by the tests.
#pragma once

namespace uos {

/// @brief The version this library was built as, e.g. "0.1.0".
const char* version();

}  // namespace uos
