// glTF/GLB, FBX, COLLADA and 3DS meshes through Assimp: every mesh of the file, placed by its
// node transforms and scaled to the file's declared unit, merged into one triangle soup.
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <string>
#include <vector>

#include "io/corner_index.h"
#include "io/mesh_file_readers.h"
#include "uos/core/error.h"

namespace uos::detail {

TriangleMesh read_assimp_mesh(const std::string& path) {
    Assimp::Importer importer;
    // Points and lines are no surface: drop them rather than fail the file.
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    // COLLADA's up axis would rotate a Z-up file to Assimp's Y-up; URDF and CAD tools read
    // the coordinates as written (its <unit meter> still applies).
    importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
    // Meshes of a skeleton's bones are display helpers, not the model.
    importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
    const unsigned flags = aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_PreTransformVertices |
                           aiProcess_GlobalScale | aiProcess_ValidateDataStructure;
    const aiScene* scene = importer.ReadFile(path, flags);
    if (!scene) {
        std::string why = importer.GetErrorString();
        if (why.empty()) why = "Assimp could not read it";
        throw Error(path + ": not a readable mesh file (" + why + ")");
    }
    // Assimp flags a scene of cameras and lights only as incomplete.
    if (scene->mNumMeshes == 0) throw Error(path + ": the file holds no triangles (no mesh in its scene)");
    if (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)
        throw Error(path + ": the file is incomplete (Assimp flagged it)");

    TriangleMesh mesh;
    CornerIndex corner(mesh);
    std::vector<long long> corners(3);
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
        const aiMesh* part = scene->mMeshes[m];
        if (!(part->mPrimitiveTypes & (aiPrimitiveType_TRIANGLE | aiPrimitiveType_POLYGON))) continue;
        std::vector<long long> index(part->mNumVertices);
        for (unsigned v = 0; v < part->mNumVertices; ++v) {
            const aiVector3D& p = part->mVertices[v];
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                throw Error(path + ": mesh '" + part->mName.C_Str() + "' has a vertex that is not a finite number");
            index[v] = corner(p.x, p.y, p.z);
        }
        for (unsigned f = 0; f < part->mNumFaces; ++f) {
            const aiFace& face = part->mFaces[f];
            if (face.mNumIndices < 3) continue;  // a point or line left by a mixed mesh
            corners.resize(face.mNumIndices);
            for (unsigned k = 0; k < face.mNumIndices; ++k) {
                if (face.mIndices[k] >= part->mNumVertices)
                    throw Error(path + ": mesh '" + part->mName.C_Str() + "' has a face index out of range");
                corners[k] = index[face.mIndices[k]];
            }
            add_polygon(mesh, corners, path);
        }
    }
    if (mesh.triangles.empty()) throw Error(path + ": the file holds no triangles (no mesh, or points and lines only)");
    return mesh;
}

}  // namespace uos::detail
