// set_thread_limit: TBB's parallel loops then run on at most that many threads; 0 lifts it.
#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <mutex>
#include <set>
#include <thread>

#include "uos/core/thread_limit.h"

namespace uos {
namespace {

std::size_t threads_used() {
    std::mutex m;
    std::set<std::thread::id> ids;
    tbb::parallel_for(tbb::blocked_range<int>(0, 20000, 1), [&](const auto&) {
        volatile double x = 0;
        for (int k = 0; k < 2000; ++k) x = x + k;  // long enough for other threads to join in
        const std::lock_guard<std::mutex> lock(m);
        ids.insert(std::this_thread::get_id());
    });
    return ids.size();
}

/// Whether a second thread takes part in a parallel loop: each task waits (up to 10 s) for
/// another thread to have run one, so a busy machine only delays the answer. Only for
/// loops that may use several threads: under a limit of 1 each task would wait it out.
bool a_second_thread_joins() {
    std::mutex m;
    std::set<std::thread::id> ids;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    tbb::parallel_for(tbb::blocked_range<int>(0, 64, 1), [&](const auto&) {
        {
            const std::lock_guard<std::mutex> lock(m);
            ids.insert(std::this_thread::get_id());
        }
        for (;;) {
            {
                const std::lock_guard<std::mutex> lock(m);
                if (ids.size() > 1) return;
            }
            if (std::chrono::steady_clock::now() > deadline) return;
            std::this_thread::yield();
        }
    });
    return ids.size() > 1;
}

TEST(ThreadLimit, LimitsTheParallelLoopsAndLifts) {
    const std::size_t cpus = std::max(1u, std::thread::hardware_concurrency());
    set_thread_limit(1);
    EXPECT_EQ(thread_limit(), 1u);
    EXPECT_EQ(threads_used(), 1u);
    set_thread_limit(0);
    EXPECT_EQ(thread_limit(), cpus);
    if (cpus > 1) EXPECT_TRUE(a_second_thread_joins()) << "the lifted limit still runs one thread";
}

}  // namespace
}  // namespace uos
