// Private: write a file through a temporary one renamed into place (uos::replace_output_file),
// so that a failed write leaves any existing file as it was.
#pragma once
#include <fstream>
#include <string>

#include "uos/core/output_path.h"

namespace uos::detail {

/// @brief uos::replace_output_file with a stream: check @p path for a @p kind file, open the
/// temporary file in binary mode, call @p write(stream) (which returns false on failure),
/// flush and close, then rename it over @p path (links followed, mode kept). On any failure
/// the temporary file is removed and uos::Error says what failed, naming @p path.
template <class Write>
void replace_file(const std::string& path, OutputKind kind, Write&& write) {
    replace_output_file(path, kind, [&](const std::string& temp) {
        std::ofstream os(temp, std::ios::binary | std::ios::trunc);
        if (!os) return false;
        bool ok = write(os) && static_cast<bool>(os.flush());
        os.close();
        return ok && !os.fail();
    });
}

}  // namespace uos::detail
