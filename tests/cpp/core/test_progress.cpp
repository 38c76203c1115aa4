// progress: slices and parts map a step's 0..1 onto its part of the whole, named parts
// prefix their stage names, and a callback's false becomes Cancelled.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "uos/core/error.h"
#include "uos/core/progress.h"

namespace uos {
namespace {

struct Recorder {
    std::vector<std::pair<std::string, double>> calls;
    Progress progress() {
        return Progress([this](const std::string& stage, double f) {
            calls.emplace_back(stage, f);
            return true;
        });
    }
};

TEST(Progress, SlicesAndPartsMapOntoTheirShareOfTheWhole) {
    Recorder r;
    const Progress whole = r.progress();
    const Progress second_half = whole.slice(0.5, 1.0);
    second_half.report("a", 0.0);
    second_half.report("a", 0.5);
    second_half.slice(0.5, 1.0).report("b", 1.0);  // nested: the last quarter's end
    whole.part(2, 4).report("c", 0.5);               // the third quarter's middle
    whole.report("d", 7.0);                          // clamped to 1
    whole.slice(0.2, 0.4).report("e", -1.0);         // clamped to the slice's start
    const std::vector<std::pair<std::string, double>> expected = {
        {"a", 0.5}, {"a", 0.75}, {"b", 1.0}, {"c", 0.625}, {"d", 1.0}, {"e", 0.2}};
    ASSERT_EQ(r.calls.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(r.calls[i].first, expected[i].first);
        EXPECT_DOUBLE_EQ(r.calls[i].second, expected[i].second) << i;
    }
}

TEST(Progress, NamedPartsPrefixTheirStagesAndKeepTheirShare) {
    Recorder r;
    const Progress whole = r.progress();
    const Progress link = whole.part(1, 2).named("arm");
    link.report("fit", 0.5);
    link.slice(0.5, 1.0).named("mesh 2").report("delaunay", 0.0);  // prefixes nest, outer first
    whole.report("done", 1.0);                                      // the parent is not named
    const std::vector<std::pair<std::string, double>> expected = {
        {"arm: fit", 0.75}, {"arm: mesh 2: delaunay", 0.75}, {"done", 1.0}};
    ASSERT_EQ(r.calls.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(r.calls[i].first, expected[i].first);
        EXPECT_DOUBLE_EQ(r.calls[i].second, expected[i].second) << i;
    }
}

TEST(Progress, FalseFromTheCallbackIsCancelled) {
    int calls = 0;
    const Progress stop([&](const std::string&, double) { return ++calls < 2; });
    EXPECT_NO_THROW(stop.report("s", 0.1));
    EXPECT_THROW(stop.slice(0.1, 0.2).report("s", 0.5), Cancelled);
    EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace uos
