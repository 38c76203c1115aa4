// `uos batch`.
#include "batch_command.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace uos::cli {

namespace {

// The interpreter the module is built for (cp311, the one Blender 3.4 embeds); $UOS_PYTHON
// overrides it.
const char* python_path() {
    const char* p = std::getenv("UOS_PYTHON");
    return p && *p ? p : "/usr/bin/python3";
}

// A bootstrap rather than `-m uos_batch`: a missing module becomes one clear error (exit code
// 2), the working folder is not searched for modules, and argparse's usage says `uos batch`.
const char* bootstrap =
    "import sys\n"
    "if sys.path and sys.path[0] == '':\n"
    "    del sys.path[0]  # no uos.py or uos_batch.py of the working folder\n"
    "try:\n"
    "    import uos_batch\n"
    "except ImportError as e:\n"
    "    print(f'uos batch: error: cannot import uos_batch ({e}); build the uos_python target or pip '\n"
    "          'install the uos wheel', file=sys.stderr)\n"
    "    sys.exit(2)\n"
    "sys.exit(uos_batch.main(sys.argv[1:], prog='uos batch'))\n";

}  // namespace

CLI::App* add_batch_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "batch",
        "Convert (and with --fit N [--conservative] fit) every mesh under IN_DIR to sphere files in\n"
        "OUT_DIR: uos batch IN_DIR -o OUT_DIR [--workers K] [--scheduler tcp://HOST:8786] [--timeout S]\n"
        "[--force] [--report CSV]. A local process pool by default, a Dask cluster with --scheduler;\n"
        "a CSV report row per file; reruns skip files whose output is newer. `uos batch --help` lists\n"
        "every option (runs /usr/bin/python3 -m uos_batch).");
    cmd->set_help_flag();  // --help is uos_batch's
    cmd->prefix_command();  // everything after `batch` is passed through untouched
    return cmd;
}

int run_batch(const std::vector<std::string>& args) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        // build/bin/uos finds build/python; an installed tool without it relies on the wheel.
        const fs::path modules = exe.parent_path().parent_path() / "python";
        if (fs::is_regular_file(modules / "uos_batch.py", ec)) {
            std::string path = modules.string();
            if (const char* old = std::getenv("PYTHONPATH"); old && *old) path += std::string(":") + old;
            ::setenv("PYTHONPATH", path.c_str(), 1);
        }
    }
    const char* python = python_path();
    std::vector<char*> argv{const_cast<char*>(python), const_cast<char*>("-c"), const_cast<char*>(bootstrap)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    std::fflush(nullptr);
    ::execv(python, argv.data());
    std::fprintf(stderr, "uos batch: error: cannot run %s: %s (uos batch needs Python 3 with the uos module)\n",
                 python, std::strerror(errno));
    return 2;
}

}  // namespace uos::cli
