#include "drumbeat/analyzer/output_file.hpp"

#include "drumbeat/schema/error.hpp"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fmt/format.h>
#include <unistd.h>

namespace drumbeat::analyzer {

namespace {
std::atomic<unsigned> g_counter{0};
} // namespace

OutputFile::OutputFile(std::filesystem::path destination) : m_dest(std::move(destination)) {
    if (m_dest.empty() || !m_dest.has_filename()) {
        throw IoError(fmt::format("output file '{}': allowed: a file path", m_dest.string()));
    }
    std::error_code ec;
    const auto status = std::filesystem::status(m_dest, ec); // through symlinks
    if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status) &&
        !std::filesystem::is_directory(status)) {
        // A FIFO, a terminal, /dev/null, /dev/stdout: written through. A temporary renamed onto
        // it replaced the pipe (or, for root, the device node in /dev) with a plain file.
        m_temp = m_dest;
        m_direct = true;
        return;
    }
    m_temp = m_dest.parent_path() /
             fmt::format(".{}.tmp-{}-{}", m_dest.filename().string(), ::getpid(), g_counter++);
}

OutputFile::~OutputFile() {
    if (!m_committed && !m_direct) { // never the device or pipe written through
        std::error_code ec;
        std::filesystem::remove(m_temp, ec); // nothing to do when it was never created
    }
}

void OutputFile::commit() {
    if (m_direct) {
        m_committed = true;
        return;
    }
    if (std::rename(m_temp.c_str(), m_dest.c_str()) != 0) {
        const int err = errno;
        throw IoError(fmt::format("cannot write output file {}: renaming {} onto it failed: {}",
                                  m_dest.string(), m_temp.string(), std::strerror(err)));
    }
    m_committed = true;
}

} // namespace drumbeat::analyzer
