/// @file surface_distance.h
/// @brief Two-sided Hausdorff and mean distance between a union of spheres and a mesh.
#pragma once
#include <cstdint>
#include <vector>

#include "uos/core/sphere_set.h"
#include "uos/core/triangle_mesh.h"

namespace uos {

/// @brief Distances between the union's surface and a mesh surface, by sampling.
struct SurfaceDistance {
    double union_to_mesh = 0;   ///< max over union-surface samples of the distance to the mesh
    double mesh_to_union = 0;   ///< max over mesh samples of the distance to the union surface
    double hausdorff = 0;       ///< the larger of the two
    double mean = 0;            ///< mean of both directions' sample distances
    double accuracy = 0;        ///< the sampling spacing: each value is within about this of the exact one
    std::size_t union_samples = 0, mesh_samples = 0;
    /// With a far distance > 0: the spheres (indices, ascending) whose part of the union's
    /// surface reaches farther than it from the mesh (stray spheres).
    std::vector<std::uint32_t> far_spheres;
};

/// @brief Sample both surfaces at @p spacing; union samples are measured to the mesh with
/// CGAL's AABB tree, mesh samples (CGAL's sample_triangle_soup grid, plus the vertices) to the nearest union sample
/// with CGAL's kd-tree.
/// @param spacing the union's sampling spacing; 0: default_distance_spacing, with the mesh
/// then sampled at 1/500 of its bounding-box diagonal unless @p mesh_spacing is given.
/// @param mesh_spacing the mesh's sampling spacing when it differs (0: @p spacing); the
/// stated accuracy is the larger of the two.
/// @param far_distance when > 0, list the spheres with a union-surface sample farther than this.
SurfaceDistance union_mesh_distance(const SphereSet& spheres, const TriangleMesh& mesh, double spacing,
                                    double mesh_spacing = 0.0, double far_distance = 0.0);

/// @brief A union's surface samples for union_mesh_distance, taken once to measure the union
/// against several meshes (sampling a dense union is most of the cost).
struct UnionSurfaceSamples {
    std::vector<Vec3> points;            ///< sample_union_surface at the spacing
    std::vector<std::uint32_t> owners;  ///< the sphere each point lies on
    double spacing = 0;
};

/// @brief The union's surface sampled at @p spacing, as union_mesh_distance samples it.
/// @throws uos::Error for an empty sphere set or a union with no surface samples.
UnionSurfaceSamples union_surface_samples(const SphereSet& spheres, double spacing);

/// @brief union_mesh_distance with the union's samples given: the same result as sampling
/// the spheres at @p samples.spacing.
SurfaceDistance union_mesh_distance(const UnionSurfaceSamples& samples, const TriangleMesh& mesh,
                                    double mesh_spacing = 0.0, double far_distance = 0.0);

/// @brief A union sampling spacing for union_mesh_distance: 1/500 of the mesh's bounding-box
/// diagonal, coarser when the spheres' total area would need more than about 4 million
/// samples (dense sets overlap heavily, and every sphere is sampled). The mesh itself can
/// still be sampled at 1/500 of the diagonal (mesh_spacing).
double default_distance_spacing(const SphereSet& spheres, const TriangleMesh& mesh);

}  // namespace uos
