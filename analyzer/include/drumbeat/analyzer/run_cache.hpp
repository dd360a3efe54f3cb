#pragma once
/// @file run_cache.hpp
/// Loaded runs of the query service, least recently used first out, bounded by bytes
/// (CachedRun::bytes). An entry is reloaded when its file's size or modification time changed
/// since it was loaded. A run that would need more than the whole budget
/// (CachedRun::bytes_needed) is refused before it is loaded: ServiceError too_large. Thread-safe;
/// loading happens under the lock (one load at a time).
#include "drumbeat/analyzer/cached_run.hpp"

#include <cstdint>
#include <filesystem>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>

namespace drumbeat::analyzer {

struct RunCacheStats {
    std::size_t entries = 0;
    std::size_t bytes = 0;
    std::size_t max_bytes = 0;
    std::uint64_t hits = 0;
    std::uint64_t misses = 0;  ///< loads, reloads included
    std::uint64_t reloads = 0; ///< loads because the file changed
    std::uint64_t evictions = 0;
};

class RunCache {
public:
    explicit RunCache(std::size_t max_bytes) : m_max_bytes(max_bytes) {}

    /// The run at `path` (canonical), from memory when the file is unchanged. `hit` says which.
    /// Throws what CachedRun::load throws, and IoError when the file cannot be stat'ed.
    [[nodiscard]] std::shared_ptr<const CachedRun> get(const std::filesystem::path& path,
                                                       bool& hit);
    [[nodiscard]] RunCacheStats stats() const;

private:
    struct Entry {
        std::filesystem::path path;
        std::uintmax_t size = 0;
        std::filesystem::file_time_type mtime;
        std::shared_ptr<const CachedRun> run;
        std::size_t bytes = 0;
    };
    void evict_to(std::size_t budget);

    std::size_t m_max_bytes;
    mutable std::mutex m_mutex;
    std::list<Entry> m_lru; ///< front = most recently used
    std::unordered_map<std::string, std::list<Entry>::iterator> m_index;
    RunCacheStats m_stats;
};

} // namespace drumbeat::analyzer
