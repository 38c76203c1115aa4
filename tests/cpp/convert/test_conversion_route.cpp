// conversion_route: route names, and the automatic choice (the level set for closed meshes,
// the winding number for open ones).
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <map>

#include "test_sampling.h"
#include "test_shapes.h"
#include "test_support.h"
#include "uos/convert/conversion_route.h"
#include "uos/convert/convert.h"
#include "uos/core/error.h"
#include "uos/convert/internal/fast_winding_number.h"
#include "uos/io/mesh_io.h"
#include "uos/convert/internal/mesh_orientation.h"
#include "uos/measure/surface_distance.h"
#include "uos/surface/union_surface.h"

namespace uos {
namespace {

using test::surface_samples;
using test::union_iou;


TEST(ConversionRoute, NamesRoundTripAndUnknownOnesAreErrors) {
    for (Route r : all_routes()) {
        EXPECT_EQ(parse_route(route_name(r)), r);
        EXPECT_FALSE(std::string(route_description(r)).empty());
    }
    EXPECT_EQ(parse_route("Ray-Cast"), Route::RayCast);
    try {
        parse_route("flood");
        ADD_FAILURE();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("winding"), std::string::npos) << e.what();
    }
    EXPECT_EQ(parse_verification("view rays"), Verification::ViewRays);
    EXPECT_EQ(parse_verification("sight-lines"), Verification::SightLines);
    EXPECT_THROW(parse_verification("maybe"), Error);
}

TEST(ConversionRoute, AutoPicksVolumeForClosedAndWindingForOpenMeshes) {
    const auto mesh = read_mesh(test::cgal_mesh("knot1.off"));
    EXPECT_EQ(choose_mesh_route(mesh, Route::Auto).route, Route::Volume);
    const auto holed = test::punch_holes(mesh, 0.05, 3);
    const auto choice = choose_mesh_route(holed, Route::Auto);
    EXPECT_EQ(choice.route, Route::Winding);
    EXPECT_NE(choice.reason.find("border edges"), std::string::npos) << choice.reason;
    EXPECT_EQ(choose_mesh_route(holed, Route::RayCast).route, Route::RayCast);
    EXPECT_THROW(choose_mesh_route(holed, Route::Scan), Error);

    MeshConversionOptions o;
    o.convert.resolution = 40;
    const auto r = convert_mesh_route(holed, o);
    EXPECT_EQ(r.route, "winding");
    EXPECT_EQ(r.route_reason, choice.reason);
    const auto direct = convert_mesh_winding(holed, o.convert);
    ASSERT_EQ(r.spheres.size(), direct.spheres.size());
    EXPECT_TRUE((r.spheres.radii.array() == direct.spheres.radii.array()).all());
}

}  // namespace
}  // namespace uos
