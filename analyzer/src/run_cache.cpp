#include "drumbeat/analyzer/run_cache.hpp"

#include "drumbeat/analyzer/service_error.hpp"
#include "drumbeat/schema/error.hpp"

#include <fmt/format.h>
#include <system_error>

namespace drumbeat::analyzer {

std::shared_ptr<const CachedRun> RunCache::get(const std::filesystem::path& path, bool& hit) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    const auto mtime =
        ec ? std::filesystem::file_time_type{} : std::filesystem::last_write_time(path, ec);
    if (ec) {
        throw IoError(fmt::format("cannot stat run file '{}': {}", path.string(), ec.message()));
    }
    const std::lock_guard lock(m_mutex);
    const std::string key = path.string();
    if (auto it = m_index.find(key); it != m_index.end()) {
        if (it->second->size == size && it->second->mtime == mtime) {
            m_lru.splice(m_lru.begin(), m_lru, it->second);
            ++m_stats.hits;
            hit = true;
            return m_lru.front().run;
        }
        m_stats.bytes -= it->second->bytes;
        m_lru.erase(it->second);
        m_index.erase(it);
        ++m_stats.reloads;
    }
    hit = false;
    const std::size_t needed = CachedRun::bytes_needed(path);
    if (needed > m_max_bytes) {
        throw ServiceError(
            ServiceErrorCode::too_large,
            fmt::format("run file '{}' needs {:.1f} MiB in the cache (its event columns and "
                        "position buckets, grouped by pair type, 39 bytes per event, and frames); "
                        "the cache holds {:.1f} MiB; allowed: runs up to the cache size (start "
                        "drumbeat-analyze serve with --cache-memory {}MiB or more, or --cache-mib)",
                        path.filename().string(), static_cast<double>(needed) / 0x1p20,
                        static_cast<double>(m_max_bytes) / 0x1p20,
                        (needed + (std::size_t{1} << 20) - 1) >> 20));
    }
    ++m_stats.misses;
    evict_to(m_max_bytes - needed); // room before loading: the budget bounds the peak
    auto run = std::make_shared<const CachedRun>(CachedRun::load(path));
    const std::size_t bytes = run->bytes();
    if (bytes <= m_max_bytes) {
        evict_to(m_max_bytes - bytes);
        m_lru.push_front(Entry{path, size, mtime, run, bytes});
        m_index[key] = m_lru.begin();
        m_stats.bytes += bytes;
    }
    return run;
}

void RunCache::evict_to(std::size_t budget) {
    while (m_stats.bytes > budget && !m_lru.empty()) {
        m_stats.bytes -= m_lru.back().bytes;
        m_index.erase(m_lru.back().path.string());
        m_lru.pop_back();
        ++m_stats.evictions;
    }
}

RunCacheStats RunCache::stats() const {
    const std::lock_guard lock(m_mutex);
    RunCacheStats s = m_stats;
    s.entries = m_lru.size();
    s.max_bytes = m_max_bytes;
    return s;
}

} // namespace drumbeat::analyzer
