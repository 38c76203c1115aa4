// `uos match` and `uos morph`.
#include "match_commands.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "option_checks.h"
#include "uos/core/error.h"
#include "uos/match/morph.h"
#include "uos/core/output_path.h"
#include "uos/match/registration.h"
#include "uos/match/shape_distance.h"
#include "uos/io/sphere_io.h"

namespace uos::cli {
namespace {

MatchOptions match_options(const MatchArgs& a) {
    if (a.weights.size() != 3) throw Error("--weights takes three numbers: position size feature");
    MatchOptions o;
    o.weights = {a.weights[0], a.weights[1], a.weights[2]};
    o.alignment = a.alignment == "keep" ? Alignment::KeepTransforms : Alignment::Moments;
    o.iterations = a.iterations;
    o.segmentation = a.segmentation;
    return o;
}

std::vector<SphereSet> read_all(const std::vector<std::string>& paths) {
    std::vector<SphereSet> out;
    for (const auto& p : paths) {
        SphereSet s = read_spheres(p);
        if (s.empty()) throw Error(p + ": has no spheres");
        validate_spheres(s, p);
        out.push_back(std::move(s));
    }
    return out;
}

/// Runs @p work, naming the files in its errors ("a.ply (A), b.ply (B): ..." for two).
template <class Work>
auto naming_files(const std::vector<std::string>& paths, const Work& work) {
    try {
        return work();
    } catch (const Cancelled&) {
        throw;
    } catch (const Error& e) {
        std::string names;
        for (std::size_t i = 0; i < paths.size(); ++i) {
            if (i) names += ", ";
            names += paths[i];
            if (paths.size() == 2) names += i == 0 ? " (A)" : " (B)";
        }
        throw Error(names + ": " + e.what());
    }
}

void print_matrix(const Eigen::Matrix4d& m) {
    for (int r = 0; r < 4; ++r)
        std::printf("  %12.6f %12.6f %12.6f %12.6f\n", m(r, 0), m(r, 1), m(r, 2), m(r, 3));
}

void add_shared(CLI::App* cmd, MatchArgs& a) {
    cmd->add_option("--weights", a.weights, "weights of position, size and feature distance, each in [0, 1] (default 1 1 1)")
        ->expected(3);
    cmd->add_option("--alignment", a.alignment,
                    "'moments' (centres of mass, principal axes and diameters; default) or 'keep' (the files' "
                    "own orientation)")
        ->check(CLI::IsMember({"moments", "keep"}));
    cmd->add_option("--iterations", a.iterations, "extra rounds of match + rigid registration (default 0)")
        ->check(uos::cli::non_negative_number());
    cmd->add_flag("--segmentation", a.segmentation, "keep matched spheres within matched parts (thesis 6.3.2)");
}

}  // namespace

std::pair<CLI::App*, CLI::App*> add_match_commands(CLI::App& app, MatchArgs& m, MatchArgs& mo) {
    auto* match = app.add_subcommand(
        "match",
        "Match the spheres of two sphere files (thesis ch. 6): print their normalised shape distance\n"
        "(mean matched sphere distance under --weights, 0 for equal shapes, normally at most 3) and\n"
        "the 4x4 matrix registering A onto B (from the alignment, repeated position-led matching and\n"
        "least squares on the closest half of the pairs; column vectors: x_B = M x_A; --weights and\n"
        "--iterations apply to the distance only). With more than two files, print the matrix of\n"
        "shape distances (no registration).");
    match->add_option("INPUTS", m.inputs, "sphere files (.ply with x y z radius), at least two")->required()->expected(2, -1);
    add_shared(match, m);
    match->add_option("--register", m.kind, "class of the registration: rigid, similarity (default) or affine")
        ->check(CLI::IsMember({"rigid", "similarity", "affine"}));
    match->add_option("--pairs", m.pairs, "write the matched pairs as CSV: index in A, index in B, distance");

    auto* morph = app.add_subcommand(
        "morph",
        "Morph through two or more sphere files (thesis 6.4.4): match consecutive files and write\n"
        "--frames PLY files frame_0000.ply ... into --output (new or without frames), the first equal\n"
        "to the first file's union and the last to the last's; centres move on straight lines or\n"
        "screw arcs, radii linearly.");
    morph->add_option("INPUTS", mo.inputs, "sphere files (.ply with x y z radius), at least two")->required()->expected(2, -1);
    morph->add_option("--frames", mo.frames, "number of frames to write (>= 2)")->required()->check(uos::cli::number_in(2, 100000, true));
    morph->add_option("-o,--output", mo.output, "folder for the frames (created if missing)")->required();
    morph->add_option("--path", mo.path, "'straight' (default) or 'arc'")->check(CLI::IsMember({"straight", "arc"}));
    add_shared(morph, mo);
    morph->add_flag("--ascii", mo.ascii, "write ascii PLY files instead of binary little-endian");
    morph->add_flag("-q,--quiet", mo.quiet, "no progress on stderr");
    return {match, morph};
}

int run_match(const MatchArgs& a) {
    if (!a.pairs.empty()) {  // before any work
        check_output_path(a.pairs, OutputKind::Table);
        check_output_not_input(a.pairs, a.inputs);
    }
    const auto models = read_all(a.inputs);
    const MatchOptions o = match_options(a);
    if (models.size() > 2) {
        if (!a.pairs.empty()) throw Error("--pairs needs exactly two files");
        const Eigen::MatrixXd d = naming_files(a.inputs, [&] { return distance_matrix(models, o); });
        std::printf("shape distances (%zu models):\n", models.size());
        for (std::size_t i = 0; i < models.size(); ++i) {
            std::printf("  %-24s", std::filesystem::path(a.inputs[i]).filename().string().c_str());
            for (std::size_t j = 0; j < models.size(); ++j) std::printf(" %8.5f", d(Eigen::Index(i), Eigen::Index(j)));
            std::printf("\n");
        }
        return 0;
    }
    const SphereMatch m = naming_files(a.inputs, [&] { return match_spheres(models[0], models[1], o); });
    std::printf("%s: %zu spheres, %s: %zu spheres\n", a.inputs[0].c_str(), models[0].size(), a.inputs[1].c_str(),
                models[1].size());
    std::printf("shape distance %.6f (%zu pairs, %zu optimal)\n", m.shape_distance, m.pairs.size(), m.optimal_pairs);
    std::fflush(stdout);
    RegistrationOptions ro;
    ro.kind = a.kind == "rigid" ? TransformKind::Rigid : a.kind == "affine" ? TransformKind::Affine : TransformKind::Similarity;
    ro.match.alignment = o.alignment;
    ro.match.segmentation = o.segmentation;
    const Registration reg = naming_files(a.inputs, [&] { return register_spheres(models[0], models[1], ro); });
    std::printf("%s registration A -> B (%d fits%s, RMS %.6g):\n", a.kind.c_str(), reg.iterations,
                reg.converged ? ", converged" : "", reg.rms);
    print_matrix(reg.transform);
    if (!a.pairs.empty()) {
        replace_output_file(a.pairs, OutputKind::Table, [&](const std::string& temp) {
            std::ofstream out(temp);
            out << "a,b,distance\n";
            for (std::size_t k = 0; k < m.pairs.size(); ++k)
                out << m.pairs[k][0] << ',' << m.pairs[k][1] << ',' << m.cost[k] << '\n';
            out.close();
            return !out.fail();
        });
        std::printf("wrote %zu pairs to %s\n", m.pairs.size(), a.pairs.c_str());
    }
    return 0;
}

int run_morph(const MatchArgs& a) {
    namespace fs = std::filesystem;
    if (a.output.empty()) throw Error("no output folder given (the --output path is empty)");
    const auto models = read_all(a.inputs);
    if (fs::exists(a.output) && !fs::is_directory(a.output)) throw Error(a.output + ": exists and is not a folder");
    if (fs::exists(a.output))
        for (const auto& entry : fs::directory_iterator(a.output))
            if (entry.path().filename().string().rfind("frame_", 0) == 0)
                throw Error(a.output + ": already holds frames (" + entry.path().filename().string() +
                            "); give an empty or new folder");
    MorphOptions o;
    o.match = match_options(a);
    o.path = a.path == "arc" ? MorphPathKind::Arc : MorphPathKind::Straight;
    const Morph m = naming_files(a.inputs, [&] { return build_morph(models, o); });  // all before any file is written
    // Frames go to a sibling folder first and move in at the end, so a failure leaves no
    // partial set behind.
    // The staging folder is a new one of our own, .NAME.uos-XXXXXX.tmp: no folder of the
    // user's is reused or removed. Beside the real folder when --output is a link to one.
    fs::path target = fs::absolute(a.output);
    if (target.filename().empty()) target = target.parent_path();  // "frames/"
    if (fs::exists(target)) target = fs::canonical(target);
    fs::path staging;
    std::random_device random;
    for (int attempt = 0;; ++attempt) {
        std::string tag;
        for (int i = 0; i < 6; ++i) tag += "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"[random() % 62];
        staging = target.parent_path() / ("." + target.filename().string() + ".uos-" + tag + ".tmp");
        if (::mkdir(staging.c_str(), 0777) == 0) break;
        if (errno != EEXIST || attempt == 100)
            throw Error(a.output + ": cannot make a folder in " + target.parent_path().string() + ": " +
                        std::strerror(errno));
    }
    try {
        for (int f = 0; f < a.frames; ++f) {
            char name[32];
            std::snprintf(name, sizeof(name), "frame_%04d.ply", f);
            write_spheres((staging / name).string(), interpolate_morph(m, double(f) / double(a.frames - 1)), a.ascii);
        }
        fs::create_directories(target);
        for (const auto& entry : fs::directory_iterator(staging)) fs::rename(entry.path(), target / entry.path().filename());
        fs::remove(staging);
    } catch (...) {
        std::error_code ignore;
        fs::remove_all(staging, ignore);
        throw;
    }
    if (!a.quiet)
        for (std::size_t s = 0; s < m.segments(); ++s)
            std::fprintf(stderr, "  segment %zu: shape distance %.6f\n", s, m.shape_distance[s]);
    std::printf("wrote %d frames of %zu spheres to %s\n", a.frames, m.tracks(), a.output.c_str());
    return 0;
}

}  // namespace uos::cli
