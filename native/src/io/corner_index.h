// Welding of corners by position, for readers whose files repeat them (internal).
#pragma once
#include <cstdint>
#include <cstring>
#include <unordered_map>

#include "uos/core/triangle_mesh.h"

namespace uos::detail {

/// One vertex per position (bit for bit, -0 as 0): STL repeats every corner in each triangle,
/// and Assimp's meshes split a corner wherever its normal or texture coordinate changes.
class CornerIndex {
public:
    explicit CornerIndex(TriangleMesh& mesh) : mesh_(mesh) {}
    long long operator()(double x, double y, double z) {
        Key k{bits(x), bits(y), bits(z)};
        auto [it, added] = index_.emplace(k, static_cast<long long>(mesh_.vertices.size()));
        if (added) mesh_.vertices.emplace_back(x, y, z);
        return it->second;
    }

private:
    struct Key {
        std::uint64_t a, b, c;
        bool operator==(const Key& o) const { return a == o.a && b == o.b && c == o.c; }
    };
    struct Hash {
        std::size_t operator()(const Key& k) const {
            return std::size_t(k.a * 0x9E3779B97F4A7C15ull ^ (k.b + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full ^
                               (k.c >> 7) * 0x165667B19E3779F9ull ^ k.c);
        }
    };
    static std::uint64_t bits(double v) {
        if (v == 0) v = 0;  // -0 and 0 are one position
        std::uint64_t b;
        std::memcpy(&b, &v, 8);
        return b;
    }
    TriangleMesh& mesh_;
    std::unordered_map<Key, long long, Hash> index_;
};

}  // namespace uos::detail
