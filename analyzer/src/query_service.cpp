#include "drumbeat/analyzer/query_service.hpp"

#include "drumbeat/analyzer/service_error.hpp"
#include "drumbeat/schema/run_meta_json.hpp"
#include "drumbeat/schema/version.hpp"

#include <algorithm>
#include <cctype>
#include <fmt/format.h>
#include <new>
#include <unistd.h>

namespace drumbeat::analyzer {

using nlohmann::json;

std::size_t QueryServiceOptions::default_cache_bytes() noexcept {
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long page = sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || page <= 0) {
        return std::size_t{2} << 30;
    }
    return static_cast<std::size_t>(pages) / 2 * static_cast<std::size_t>(page);
}

QueryService::QueryService(QueryServiceOptions options)
    : m_options(std::move(options)), m_data(m_options.data_dir), m_cache(m_options.cache_bytes) {}

namespace {

/// "a-b" → "a_b": the request field of a command-line option's name.
std::string field_of(std::string_view option) {
    std::string f(option);
    std::replace(f.begin(), f.end(), '-', '_');
    return f;
}

} // namespace

std::string QueryService::request_wording(const ConfigError& e) {
    // Analysis code shared with the CLI names its options ("--window: ..."); a service client
    // sent request fields, so "--window" becomes "/window" and "give --pairs" "give \"pairs\"".
    std::string message = e.what();
    const std::string& pointer = e.pointer();
    if (!pointer.empty() && message.rfind(pointer + ": ", 0) == 0) {
        message.erase(0, pointer.size() + 2);
    }
    std::string out;
    for (std::size_t k = 0; k < message.size();) {
        if (message.compare(k, 2, "--") == 0 && k + 2 < message.size() &&
            std::islower(static_cast<unsigned char>(message[k + 2])) != 0) {
            std::size_t end = k + 2;
            while (end < message.size() &&
                   (std::islower(static_cast<unsigned char>(message[end])) != 0 ||
                    message[end] == '-')) {
                ++end;
            }
            out += fmt::format("\"{}\"",
                               field_of(std::string_view(message).substr(k + 2, end - k - 2)));
            k = end;
        } else {
            out.push_back(message[k]);
            ++k;
        }
    }
    if (pointer.rfind("--", 0) == 0) {
        return fmt::format("/{}: {}", field_of(std::string_view(pointer).substr(2)), out);
    }
    return pointer.empty() ? out : fmt::format("{}: {}", pointer, out);
}

std::string QueryService::error_reply(const char* code, const std::string& message) {
    return json{{"ok", false}, {"error", {{"code", code}, {"message", message}}}}.dump(
        -1, ' ', false, json::error_handler_t::replace);
}

std::string QueryService::handle(std::string_view request) {
    return handle_json(request).dump(-1, ' ', false, json::error_handler_t::replace);
}

json QueryService::handle_json(std::string_view request) {
    ++m_requests;
    json id;
    const auto fail = [&](const char* code, const std::string& message) {
        ++m_errors;
        json reply{{"ok", false}, {"error", {{"code", code}, {"message", message}}}};
        if (!id.is_null()) {
            reply["id"] = id;
        }
        return reply;
    };
    try {
        const json parsed = parse_request(request, m_options.limits);
        if (parsed.contains("id")) {
            const json& given = parsed["id"];
            if (given.is_string() ? given.get_ref<const std::string&>().size() <= 256
                                  : (given.is_number() || given.is_boolean())) {
                id = given;
            } else {
                return fail("bad_request", "/id: allowed: a number, a boolean or a string of "
                                           "at most 256 bytes");
            }
        }
        json reply{{"ok", true}, {"result", dispatch(parsed)}};
        if (!id.is_null()) {
            reply["id"] = id;
        }
        return reply;
    } catch (const ServiceError& e) {
        return fail(to_string(e.code()), e.what());
    } catch (const ConfigError& e) {
        return fail("bad_request", request_wording(e));
    } catch (const SchemaMismatch& e) {
        return fail("bad_run", e.what());
    } catch (const IoError& e) {
        return fail("bad_run", e.what());
    } catch (const json::exception& e) {
        return fail("bad_request", fmt::format("malformed field: {}", e.what()));
    } catch (const std::bad_alloc&) {
        return fail("too_large", "the request needs more memory than the service has");
    } catch (const std::exception& e) {
        return fail("internal", e.what());
    } catch (...) {
        return fail("internal", "unknown exception");
    }
}

json QueryService::dispatch(const json& request) {
    const std::string& op = request["op"].get_ref<const std::string&>();
    if (op == "ping") {
        check_fields(request, {});
        return {{"pong", true},
                {"schema_version", schema::kSchemaVersion},
                {"software_version", schema::kSoftwareVersion}};
    }
    if (op == "list") {
        return op_list(request);
    }
    if (op == "info") {
        return op_info(request);
    }
    if (op == "rrte") {
        return op_rrte(request);
    }
    if (op == "si") {
        return op_si(request);
    }
    if (op == "stats") {
        return op_stats(request);
    }
    if (op == "shutdown") {
        check_fields(request, {});
        if (!m_options.allow_shutdown) {
            throw ServiceError(ServiceErrorCode::forbidden,
                               "shutdown is disabled; start the service with --allow-shutdown");
        }
        m_shutdown = true;
        return {{"stopping", true}};
    }
    throw ServiceError(ServiceErrorCode::unknown_op,
                       fmt::format("unknown op '{}'; allowed: ping, list, info, rrte, si, stats, "
                                   "shutdown",
                                   op.substr(0, 60)));
}

std::shared_ptr<const CachedRun> QueryService::load(const std::string& name, bool& hit) {
    const auto path = m_data.resolve(name);
    try {
        return m_cache.get(path, hit);
    } catch (const ServiceError&) {
        throw; // too_large: the run does not fit the cache
    } catch (const Error& e) {
        throw ServiceError(ServiceErrorCode::bad_run,
                           fmt::format("run '{}' cannot be read: {}", name, e.what()));
    }
}

json QueryService::op_list(const json& request) const {
    check_fields(request, {});
    bool truncated = false;
    json runs = json::array();
    for (const auto& e : m_data.list(m_options.limits.max_list_entries, truncated)) {
        runs.push_back({{"name", e.name}, {"bytes", e.size}, {"mtime", e.mtime}});
    }
    return {{"runs", std::move(runs)}, {"truncated", truncated}};
}

json QueryService::op_info(const json& request) {
    check_fields(request, {"run"});
    const std::string name = *string_field(request, "run", true);
    bool hit = false;
    const auto run = load(name, hit);
    const schema::RunMeta& m = run->meta();
    json species = json::array();
    for (const auto& s : m.species) {
        species.push_back(schema::species_to_json(s));
    }
    json pairs = json::array();
    for (const auto& p : m.pairs.entries()) {
        pairs.push_back(p.name);
    }
    return {{"run", name},
            {"run_id", m.run_id},
            {"schema_version", m.schema_version},
            {"software_version", m.software_version},
            {"seed", m.seed},
            {"drum",
             {{"diameter", m.drum_diameter}, {"length", m.drum_length}, {"speed", m.drum_speed}}},
            {"frame_interval", m.frame_interval},
            {"segment_interval", m.segment_interval},
            {"species", std::move(species)},
            {"pairs", std::move(pairs)},
            {"particles", m.particles.size()},
            {"events", run->event_count()},
            {"frames", run->frames().size()},
            {"span", {run->span().t0, run->span().t1}},
            {"end_time", run->end_time()},
            {"complete", run->complete()},
            {"cached_bytes", run->bytes()},
            {"cache", hit ? "hit" : "miss"}};
}

json QueryService::op_stats(const json& request) const {
    check_fields(request, {});
    const RunCacheStats s = m_cache.stats();
    const ServiceLimits& l = m_options.limits;
    return {{"requests", m_requests.load()},
            {"errors", m_errors.load()},
            {"cache",
             {{"entries", s.entries},
              {"bytes", s.bytes},
              {"max_bytes", s.max_bytes},
              {"hits", s.hits},
              {"misses", s.misses},
              {"reloads", s.reloads},
              {"evictions", s.evictions}}},
            {"limits",
             {{"max_request_bytes", l.max_request_bytes},
              {"max_grid_n", l.max_grid_n},
              {"max_grid_cells", l.max_grid_cells},
              {"max_total_cells", l.max_total_cells},
              {"max_grids", l.max_grids},
              {"max_windows", l.max_windows},
              {"max_si_frames", l.max_si_frames},
              {"max_si_work", l.max_si_work},
              {"max_repeats", l.max_repeats},
              {"max_list_entries", l.max_list_entries}}}};
}

} // namespace drumbeat::analyzer
