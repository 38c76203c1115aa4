// libFuzzer target: uos::is_point_cloud_ply and uos::read_point_cloud (range scans and
// oriented point clouds: x, y, z with normals, view directions or a scanner_position comment).
#include "fuzz_common.h"
#include "uos/io/point_cloud_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const uos_fuzz::TempFile file("pointcloud", ".ply");
    const std::string& path = file.write(data, size);
    try {
        (void)uos::is_point_cloud_ply(path);
    } catch (const uos::Error& e) {
        uos_fuzz::check_error_text(e, data, size);
    }
    uos::RangeScan scan;
    try {
        scan = uos::read_point_cloud(path);
    } catch (const uos::Error& e) {
        uos_fuzz::check_error_text(e, data, size);
        return 0;
    }
    // read_point_cloud promises a non-empty scan that validate_scan accepts.
    if (scan.points.empty()) uos_fuzz::finding("read_point_cloud returned no points");
    try {
        uos::validate_scan(scan, path);
    } catch (const uos::Error& e) {
        uos_fuzz::finding(std::string("read_point_cloud returned a scan validate_scan refuses: ") + e.what());
    }
    return 0;
}
