#include "uos/core/output_path.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <random>

#include "uos/core/error.h"

namespace uos {
namespace {

namespace fs = std::filesystem;

const char* kind_name(OutputKind kind) {
    switch (kind) {
        case OutputKind::Spheres: return "sphere file";
        case OutputKind::Mesh: return "mesh file";
        case OutputKind::PointCloud: return "point-cloud file";
        case OutputKind::Volume: return "VDB file";
        case OutputKind::Table: return "CSV file";
        case OutputKind::Urdf: return "URDF file";
        case OutputKind::Yaml: return "YAML file";
        case OutputKind::Mjcf: return "MJCF file";
        case OutputKind::Json: return "JSON file";
    }
    return "file";
}

std::string lower_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

/// ".obj, .off, .ply or .stl"
std::string listed(const std::vector<std::string>& exts) {
    std::string s;
    for (std::size_t i = 0; i < exts.size(); ++i)
        s += (i == 0 ? "" : i + 1 == exts.size() ? " or " : ", ") + exts[i];
    return s;
}

void check_extension(const std::string& path, OutputKind kind) {
    const auto& exts = output_extensions(kind);
    const std::string ext = lower_extension(path);
    if (std::find(exts.begin(), exts.end(), ext) != exts.end()) return;
    const std::string must = std::string("a ") + kind_name(kind) + " must end in " + listed(exts);
    if (ext.empty()) throw Error(path + ": the file name has no extension; " + must);
    throw Error(path + ": unknown extension \"" + fs::path(path).extension().string() + "\"; " + must);
}

std::string errno_text(int e) { return std::strerror(e); }

/// Where and how @p path is written.
struct Plan {
    fs::path target;        ///< the file replaced or created (symbolic links followed)
    std::string who;        ///< @p path, or "path (a link to target)", for messages
    bool in_place = false;  ///< an existing character device: written directly
    bool exists = false;    ///< target is an existing regular file
    struct stat st {};      ///< of the existing target
};

/// The checks of check_output_path; nothing is changed.
Plan plan_output(const std::string& path, OutputKind kind) {
    if (path.empty()) throw Error(std::string("no output file given (the path of the ") + kind_name(kind) + " is empty)");
    Plan plan;
    plan.who = path;
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode)) {
        // A character device (/dev/null, a terminal): written in place, in the kind's format,
        // which for a mesh only the extension can name (tables, too, have always needed one).
        if (kind == OutputKind::Mesh || kind == OutputKind::Table) check_extension(path, kind);
        if (::access(path.c_str(), W_OK) != 0) throw Error(path + ": cannot write: " + errno_text(errno));
        plan.in_place = true;
        plan.target = path;
        return plan;
    }
    check_extension(path, kind);

    // Follow the symbolic links of the last component: the file they end at is replaced.
    fs::path p(path);
    for (int hops = 0;; ++hops) {
        struct stat ls {};
        if (::lstat(p.c_str(), &ls) != 0) {
            const int e = errno;
            if (e != ENOENT) throw Error(plan.who + ": cannot write: " + errno_text(e));
            break;  // a new file
        }
        if (!S_ISLNK(ls.st_mode)) {
            plan.exists = true;
            plan.st = ls;
            break;
        }
        if (hops == 40) throw Error(path + ": cannot write: too many levels of symbolic links");
        std::error_code ec;
        const fs::path to = fs::read_symlink(p, ec);
        if (ec) throw Error(path + ": cannot read the symbolic link " + p.string() + ": " + ec.message());
        p = to.is_absolute() ? to : p.parent_path() / to;
        plan.who = path + " (a link to " + p.string() + ")";
    }
    plan.target = p;
    const std::string& who = plan.who;
    if (plan.exists) {
        const mode_t m = plan.st.st_mode;
        if (S_ISDIR(m)) throw Error(who + ": is a folder, not a file");
        if (S_ISFIFO(m)) throw Error(who + ": is a named pipe (FIFO); uos writes regular files only (or a "
                                           "character device such as /dev/null)");
        if (S_ISSOCK(m)) throw Error(who + ": is a socket; uos writes regular files only");
        if (S_ISBLK(m)) throw Error(who + ": is a block device; uos writes regular files only");
        if (!S_ISREG(m)) throw Error(who + ": is not a regular file; uos writes regular files only");
        // No write bit at all counts as read-only even for root, who could write anyway.
        if ((m & 0222) == 0 || ::access(p.c_str(), W_OK) != 0) throw Error(who + ": the file is read-only");
    }
    // The new file is made beside the target and renamed over it: the folder must take it.
    const fs::path folder = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    struct stat fst {};
    if (::stat(folder.c_str(), &fst) != 0) {
        const int e = errno;
        if (e == ENOENT) throw Error(who + ": cannot write: the folder " + folder.string() + " does not exist");
        throw Error(who + ": cannot write in the folder " + folder.string() + ": " + errno_text(e));
    }
    if (!S_ISDIR(fst.st_mode)) throw Error(who + ": cannot write: " + folder.string() + " is not a folder");
    if (::access(folder.c_str(), W_OK | X_OK) != 0)
        throw Error(who + ": cannot write in the folder " + folder.string() + ": " + errno_text(errno));
    return plan;
}

/// Six letters or digits, different in every call and process.
std::string random_tag() {
    static const char letters[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
    static std::atomic<unsigned long long> counter{0};
    thread_local std::mt19937_64 engine([] {
        std::random_device rd;
        const auto now = static_cast<unsigned long long>(std::chrono::steady_clock::now().time_since_epoch().count());
        std::seed_seq seq{rd(), rd(), unsigned(::getpid()), unsigned(now), unsigned(now >> 32)};
        return std::mt19937_64(seq);
    }());
    unsigned long long x = engine() ^ (counter++ * 0x9E3779B97F4A7C15ull);
    std::string tag;
    for (int i = 0; i < 6; ++i, x /= 62) tag += letters[x % 62];
    return tag;
}

}  // namespace

const std::vector<std::string>& output_extensions(OutputKind kind) {
    static const std::vector<std::string> ply{".ply"}, mesh{".obj", ".off", ".ply", ".stl"}, vdb{".vdb"},
        table{".csv", ".txt"}, urdf{".urdf"}, yaml{".yaml", ".yml"}, mjcf{".xml", ".mjcf"}, json{".json"};
    switch (kind) {
        case OutputKind::Mesh: return mesh;
        case OutputKind::Volume: return vdb;
        case OutputKind::Table: return table;
        case OutputKind::Urdf: return urdf;
        case OutputKind::Yaml: return yaml;
        case OutputKind::Mjcf: return mjcf;
        case OutputKind::Json: return json;
        case OutputKind::Spheres:
        case OutputKind::PointCloud: break;
    }
    return ply;
}

void check_output_path(const std::string& path, OutputKind kind) { plan_output(path, kind); }

void check_output_not_input(const std::string& output, const std::vector<std::string>& inputs) {
    std::error_code ec;
    if (output.empty() || !fs::is_regular_file(output, ec)) return;  // a new file, or /dev/null
    for (const auto& input : inputs) {
        if (input.empty() || !fs::equivalent(output, input, ec) || ec) continue;
        throw Error(output + ": is also an input" + (input == output ? "" : " (" + input + ")") +
                    ": write the output to another file");
    }
}

void replace_output_file(const std::string& path, OutputKind kind,
                         const std::function<bool(const std::string& temp)>& write) {
    const Plan plan = plan_output(path, kind);
    const std::string failed = path + ": writing the " + kind_name(kind) + " failed (disk full?)";
    if (plan.in_place) {
        if (!write(path)) throw Error(failed);
        return;
    }

    // A new file of our own beside the target (O_EXCL: nothing of the user's is opened).
    const fs::path folder = plan.target.parent_path();
    std::string name = plan.target.filename().string();
    if (name.size() > 200) name.resize(200);  // room for the tag within NAME_MAX
    std::string temp;
    int fd = -1;
    for (int attempt = 0; fd < 0; ++attempt) {
        temp = (folder / ("." + name + ".uos-" + random_tag() + ".tmp")).string();
        fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);  // 0666 less the umask
        if (fd < 0 && (errno != EEXIST || attempt == 100))
            throw Error(plan.who + ": cannot write: cannot create a file in " +
                        (folder.empty() ? std::string(".") : folder.string()) + ": " + errno_text(errno));
    }
    if (plan.exists) {  // the replaced file's owner, group and mode (chown first: it can clear set-id bits)
        struct stat mine {};
        if (::fstat(fd, &mine) == 0 && (mine.st_uid != plan.st.st_uid || mine.st_gid != plan.st.st_gid))
            if (::fchown(fd, plan.st.st_uid, plan.st.st_gid) != 0 && mine.st_gid != plan.st.st_gid)
                (void)!::fchown(fd, uid_t(-1), plan.st.st_gid);
        (void)!::fchmod(fd, plan.st.st_mode & 07777);
    }
    ::close(fd);

    bool ok = false;
    try {
        ok = write(temp);
    } catch (...) {
        ::unlink(temp.c_str());
        throw;
    }
    if (!ok) {
        ::unlink(temp.c_str());
        throw Error(failed);
    }
    if (::rename(temp.c_str(), plan.target.c_str()) != 0) {
        const int e = errno;
        ::unlink(temp.c_str());
        throw Error(plan.who + ": cannot replace the file: " + errno_text(e));
    }
}

}  // namespace uos
