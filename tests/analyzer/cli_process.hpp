#pragma once
/// drumbeat-analyze run as a process by the CLI tests: its exit code, stdout and stderr.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace drumbeat::test {

struct CliResult {
    int rc = -1; ///< the exit code, or −1 when it did not exit (a signal)
    std::string out;
    std::string err;
};

/// A file's bytes (empty when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

/// Runs `drumbeat-analyze ARGS` in a shell, `prefix` before it (environment settings, ulimit,
/// trap), its output through stdout.txt and stderr.txt in `dir`.
inline CliResult run_analyze(const std::filesystem::path& dir, const std::string& args,
                             const std::string& prefix = "") {
    const auto bin = std::filesystem::path(DRUMBEAT_BINARY_DIR) / "bin" / "drumbeat-analyze";
    const auto out = dir / "stdout.txt";
    const auto err = dir / "stderr.txt";
    const std::string cmd =
        prefix + " " + bin.string() + " " + args + " > " + out.string() + " 2> " + err.string();
    const int status = std::system(cmd.c_str());
    CliResult r;
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

} // namespace drumbeat::test
