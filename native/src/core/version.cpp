#include "uos/core/version.h"

namespace uos {

const char* version() { return UOS_VERSION; }  // from CMake (native/CMakeLists.txt)

}  // namespace uos
