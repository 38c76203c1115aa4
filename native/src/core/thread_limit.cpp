#include "uos/core/thread_limit.h"

#include <tbb/global_control.h>

#include <memory>
#include <mutex>

namespace uos {
namespace {
std::mutex limit_mutex;
std::unique_ptr<tbb::global_control> limit;  // alive while the limit holds
}  // namespace

void set_thread_limit(std::size_t count) {
    const std::lock_guard<std::mutex> lock(limit_mutex);
    limit.reset();  // the old control goes first: TBB takes the smallest of those alive
    if (count > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, count);
}

std::size_t thread_limit() {
    return tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
}

}  // namespace uos
