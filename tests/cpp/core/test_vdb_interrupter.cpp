// vdb_interrupter: OpenVDB's checks become Progress reports at most every 0.1 s, on the
// calling thread only, with a fraction that never goes back (OpenVDB's steps count their own
// percents, and many checks carry none); a callback's false or error stops OpenVDB and is
// rethrown.
#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/vdb_interrupter.h"
#include "uos/core/error.h"

namespace uos {
namespace {

using detail::VdbInterrupter;

// Past the interrupter's 0.1 s between reports (sleep_for waits at least this long, so the
// next check is due whatever the machine's speed).
void next_report_due() { std::this_thread::sleep_for(std::chrono::milliseconds(110)); }

TEST(VdbInterrupter, ReportsAtMostEveryTenthOfASecondAndNeverGoesBack) {
    std::vector<double> seen;
    const Progress progress([&](const std::string& stage, double f) {
        EXPECT_EQ(stage, "step");
        seen.push_back(f);
        return true;
    });
    const Progress second_half = progress.slice(0.5, 1.0);  // the interrupter keeps a reference
    VdbInterrupter interrupter(second_half, "step");
    EXPECT_FALSE(interrupter.wasInterrupted(30));  // the first check is reported at once
    EXPECT_FALSE(interrupter.wasInterrupted(90));  // too soon: not reported
    next_report_due();
    EXPECT_FALSE(interrupter.wasInterrupted(-1));  // no percent: the most so far (0.3, not 0.5)
    next_report_due();
    EXPECT_FALSE(interrupter.wasInterrupted(20));  // a later step's lower percent: still 0.3
    next_report_due();
    EXPECT_FALSE(interrupter.wasInterrupted(45));
    EXPECT_NO_THROW(interrupter.rethrow());
    // Fractions of the whole: the slice maps 0.3 to 0.65 and 0.45 to 0.725.
    ASSERT_EQ(seen.size(), 4u);
    EXPECT_DOUBLE_EQ(seen[0], 0.65);
    EXPECT_DOUBLE_EQ(seen[1], 0.65);
    EXPECT_DOUBLE_EQ(seen[2], 0.65);
    EXPECT_DOUBLE_EQ(seen[3], 0.725);
}

TEST(VdbInterrupter, OtherThreadsOnlyReadTheFlag) {
    int calls = 0;
    const Progress progress([&](const std::string&, double) { return ++calls, false; });
    VdbInterrupter interrupter(progress, "step");
    bool from_worker = true;
    std::thread([&] { from_worker = interrupter.wasInterrupted(50); }).join();
    EXPECT_FALSE(from_worker);  // a worker never calls back, so nothing asked to stop yet
    EXPECT_EQ(calls, 0);
    EXPECT_TRUE(interrupter.wasInterrupted(50));  // the owner asks: the callback says stop
    EXPECT_EQ(calls, 1);
    std::thread([&] { from_worker = interrupter.wasInterrupted(60); }).join();
    EXPECT_TRUE(from_worker);  // now the workers see the flag
    EXPECT_THROW(interrupter.rethrow(), Cancelled);
}

TEST(VdbInterrupter, ACallbacksOwnErrorIsRethrownAsItIs) {
    const Progress progress([](const std::string&, double) -> bool { throw std::runtime_error("disk full"); });
    VdbInterrupter interrupter(progress, "step");
    EXPECT_TRUE(interrupter.wasInterrupted());
    EXPECT_TRUE(interrupter.wasInterrupted());  // stays stopped, without calling again
    try {
        interrupter.rethrow();
        ADD_FAILURE() << "nothing rethrown";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "disk full");
    }
}

}  // namespace
}  // namespace uos
