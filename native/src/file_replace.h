// Private: write a file through a temporary one renamed into place, so that a failed write
// leaves any existing file as it was.
#pragma once
#include <filesystem>
#include <fstream>
#include <string>

#include "uos/error.h"

namespace uos::detail {

/// @brief Open `path.part` in binary mode, call @p write(stream) (which returns false on
/// failure), flush, then rename it over @p path. On any failure the temporary file is
/// removed and uos::Error says what failed, naming @p path; @p what names the kind of file.
template <class Write>
void replace_file(const std::string& path, const std::string& what, Write&& write) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    const fs::path tmp = target.string() + ".part";
    std::error_code ec;
    bool ok = false;
    try {
        std::ofstream os(tmp, std::ios::binary);
        if (!os) throw Error(path + ": cannot write (does the folder exist and is it writable?)");
        ok = write(os) && static_cast<bool>(os.flush());
        os.close();
        ok = ok && !os.fail();
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
    if (!ok) {
        fs::remove(tmp, ec);
        throw Error(path + ": writing the " + what + " failed (disk full?)");
    }
    fs::rename(tmp, target, ec);
    if (ec) {
        const std::string why = ec.message();
        fs::remove(tmp, ec);
        throw Error(path + ": cannot replace the file: " + why);
    }
}

}  // namespace uos::detail
