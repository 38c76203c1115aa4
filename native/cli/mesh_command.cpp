// `uos mesh`.
#include "mesh_command.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>

#include "option_checks.h"
#include "uos/surface/blobby_mesh.h"
#include "uos/core/error.h"
#include "uos/io/mesh_io.h"
#include "uos/core/mesh_topology.h"
#include "uos/core/output_path.h"
#include "uos/io/sphere_io.h"
#include "uos/surface/union_mesh.h"

namespace uos::cli {

CLI::App* add_mesh_command(CLI::App& app, MeshArgs& a) {
    auto* cmd = app.add_subcommand(
        "mesh",
        "Write the surface of a sphere file as a closed triangle mesh (.obj .off .ply .stl): the\n"
        "union's exact surface (OpenVDB ParticlesToLevelSet, then volumeToMesh) or, with --blobby B,\n"
        "the blobby surface where each sphere is a soft object of radius of influence r + B, so that\n"
        "spheres closer than about B blend (thesis 2.2.4).");
    cmd->add_option("INPUT", a.input, "sphere file (.ply with x y z radius)")->required();
    cmd->add_option("-o,--output", a.output, "mesh file to write (.obj .off .ply .stl)")->required();
    cmd->add_option("--blobby", a.blobby, "blend margin B in model units (at least 1e-6 of the largest radius): mesh the blobby surface");
    cmd->add_option("--voxel-size", a.voxel_size,
                    "sampling voxel size in model units (default 0: 1/200 of the diagonal, finer for small spheres)")
        ->check(uos::cli::non_negative_number());
    cmd->add_option("--adaptivity", a.adaptivity, "volumeToMesh adaptivity in [0, 1] (default 0)")->check(uos::cli::number_in(0.0, 1.0));
    cmd->add_flag("-q,--quiet", a.quiet, "no summary on stdout");
    return cmd;
}

int run_mesh(const MeshArgs& a) {
    check_output_path(a.output, OutputKind::Mesh);  // before any work
    check_output_not_input(a.output, {a.input});
    const SphereSet spheres = read_spheres(a.input);
    if (spheres.empty()) throw Error(a.input + ": has no spheres");
    validate_spheres(spheres, a.input);
    SurfaceMeshOptions o;
    o.voxel_size = a.voxel_size;
    o.adaptivity = a.adaptivity;
    const auto t0 = std::chrono::steady_clock::now();
    TriangleMesh mesh;
    try {
        mesh = a.blobby ? blobby_mesh(spheres, *a.blobby, o) : union_mesh(spheres, o);
    } catch (const Cancelled&) {
        throw;
    } catch (const Error& e) {
        throw Error(a.input + ": " + e.what());
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_mesh(a.output, mesh);
    if (!a.quiet)
        std::printf("%zu spheres -> %s surface: %zu vertices, %zu triangles (voxel size %g, %.2f s)%s\nwrote %s\n",
                    spheres.size(), a.blobby ? "blobby" : "union", mesh.vertices.size(), mesh.triangles.size(),
                    surface_voxel_size(spheres, o), seconds, mesh_topology(mesh).closed ? ", closed" : "",
                    a.output.c_str());
    return 0;
}

}  // namespace uos::cli
