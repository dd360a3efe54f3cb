#include "drumbeat/analyzer/request_validation.hpp"

#include "drumbeat/analyzer/analysis_request.hpp"
#include "drumbeat/analyzer/service_error.hpp"
#include "drumbeat/schema/json_text.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

namespace drumbeat::analyzer {

using nlohmann::json;

namespace {

[[noreturn]] void bad(const std::string& message) {
    throw ServiceError(ServiceErrorCode::bad_request, message);
}

[[noreturn]] void too_large(const std::string& message) {
    throw ServiceError(ServiceErrorCode::too_large, message);
}

/// A short rendering of a JSON value for messages.
std::string shown(const json& v) {
    std::string s = v.dump();
    if (s.size() > 60) {
        s.resize(57);
        s.append("...");
    }
    return s;
}

int int_in(const json& v, const std::string& where, int lo, int hi) {
    if (!v.is_number_integer()) {
        bad(fmt::format("{}: {} is not an integer; allowed: {}..{}", where, shown(v), lo, hi));
    }
    if (v.is_number_unsigned() &&
        v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
        // Read as unsigned: 2^63 as a signed integer would show as a negative number.
        too_large(fmt::format("{}: {}; allowed: {}..{}", where, v.get<std::uint64_t>(), lo, hi));
    }
    const auto x = v.get<std::int64_t>();
    if (x < lo || x > hi) {
        const auto msg = fmt::format("{}: {}; allowed: {}..{}", where, x, lo, hi);
        if (x > hi) {
            too_large(msg);
        }
        bad(msg);
    }
    return static_cast<int>(x);
}

double number(const json& v, const std::string& where) {
    if (!v.is_number()) {
        bad(fmt::format("{}: {} is not a number", where, shown(v)));
    }
    const double x = v.get<double>();
    if (!std::isfinite(x)) {
        bad(fmt::format("{}: {} is not finite", where, shown(v)));
    }
    return x;
}

GridSpec grid_of(const json& g, const std::string& where, const ServiceLimits& limits) {
    GridSpec spec;
    if (g.is_number_integer()) {
        spec.n = int_in(g, where, 1, limits.max_grid_n);
    } else if (g.is_string()) {
        const auto text = g.get<std::string>();
        const bool cyl = text.rfind("cyl:", 0) == 0;
        try {
            spec = parse_grid(cyl ? std::string_view(text).substr(4) : std::string_view(text), cyl);
        } catch (const ConfigError&) {
            bad(fmt::format("{}: {}; allowed: \"N\", \"NxNxN'\" or \"cyl:NxMxN'\" with positive "
                            "integers (e.g. \"20x20x10\", \"cyl:10x36x20\")",
                            where, shown(g)));
        }
    } else if (g.is_object()) {
        for (const auto& [key, value] : g.items()) {
            if (key != "n" && key != "axial" && key != "kind" && key != "n_theta") {
                bad(fmt::format("{}: unknown field '{}'; allowed: n, axial, kind, n_theta", where,
                                key));
            }
        }
        if (!g.contains("n")) {
            bad(fmt::format("{}: missing field 'n'", where));
        }
        spec.n = int_in(g["n"], where + "/n", 1, limits.max_grid_n);
        if (g.contains("axial")) {
            spec.axial = int_in(g["axial"], where + "/axial", 1, limits.max_grid_n);
        }
        if (g.contains("kind")) {
            const json& k = g["kind"];
            if (k == "cylindrical") {
                spec.kind = GridKind::cylindrical;
            } else if (k != "cartesian") {
                bad(fmt::format("{}/kind: {}; allowed: \"cartesian\", \"cylindrical\"", where,
                                shown(k)));
            }
        }
        if (g.contains("n_theta")) {
            spec.n_theta = int_in(g["n_theta"], where + "/n_theta", 0, limits.max_grid_n);
        }
    } else {
        bad(fmt::format("{}: {}; allowed: an integer N, a string \"NxNxN'\" or "
                        "\"cyl:NxMxN'\", or an object {{n, axial, kind, n_theta}}",
                        where, shown(g)));
    }
    const int theta = spec.n_theta == 0 ? 4 * spec.n : spec.n_theta;
    if (spec.n > limits.max_grid_n || spec.axial.value_or(1) > limits.max_grid_n ||
        (spec.kind == GridKind::cylindrical && theta > 4 * limits.max_grid_n)) {
        too_large(fmt::format("{}: grid {}; allowed: n, axial <= {}", where, spec.label(),
                              limits.max_grid_n));
    }
    return spec;
}

std::vector<TimeWindow> windows_of(const json& request, const ServiceLimits& limits) {
    std::vector<TimeWindow> out;
    if (!request.contains("window")) {
        return out;
    }
    const json& w = request["window"];
    if (!w.is_array() || w.empty()) {
        bad(fmt::format("/window: {}; allowed: [t0, t1] or [[t0, t1], ...] (s)", shown(w)));
    }
    const bool single = w[0].is_number();
    const json list = single ? json::array({w}) : w;
    if (list.size() > limits.max_windows) {
        too_large(fmt::format("/window: {} windows; allowed: at most {}", list.size(),
                              limits.max_windows));
    }
    for (std::size_t k = 0; k < list.size(); ++k) {
        const std::string where = single ? "/window" : fmt::format("/window/{}", k);
        const json& p = list[k];
        if (!p.is_array() || p.size() != 2) {
            bad(fmt::format("{}: {}; allowed: [t0, t1] with t1 > t0 (s)", where, shown(p)));
        }
        const TimeWindow tw{number(p[0], where + "/0"), number(p[1], where + "/1")};
        if (!(tw.t1 > tw.t0)) {
            bad(fmt::format("{}: [{}, {}]; allowed: t1 > t0", where, tw.t0, tw.t1));
        }
        out.push_back(tw);
    }
    return out;
}

} // namespace

json parse_request(std::string_view bytes, const ServiceLimits& limits) {
    if (bytes.size() > limits.max_request_bytes) {
        too_large(fmt::format("request of {} bytes; allowed: at most {}", bytes.size(),
                              limits.max_request_bytes));
    }
    // parse_json_text checks the nesting depth with a bracket scan before parsing (a request
    // of 100,000 '[' must not recurse that deep) and refuses duplicate keys (ambiguous).
    schema::JsonTextOptions options;
    options.allowed = "one JSON object such as {\"op\": \"ping\"}";
    json request;
    try {
        request = schema::parse_json_text(bytes, "request", options);
    } catch (const schema::JsonTextError& e) {
        bad(e.what());
    }
    if (!request.is_object()) {
        bad(fmt::format("request {} is not a JSON object", shown(request)));
    }
    if (!request.contains("op") || !request["op"].is_string()) {
        bad("request has no string field 'op'; allowed ops: ping, list, info, rrte, si, stats, "
            "shutdown");
    }
    return request;
}

void check_fields(const json& request, std::initializer_list<const char*> allowed) {
    for (const auto& item : request.items()) {
        const std::string& key = item.key();
        if (key == "op" || key == "id") {
            continue;
        }
        if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
            std::string list = "op, id";
            for (const char* a : allowed) {
                list += fmt::format(", {}", a);
            }
            bad(fmt::format("unknown field '{}' for op '{}'; allowed: {}", key.substr(0, 60),
                            request["op"].get<std::string>(), list));
        }
    }
}

std::optional<std::string> string_field(const json& request, const char* key, bool required) {
    if (!request.contains(key)) {
        if (required) {
            bad(fmt::format("missing field '{}' (a string)", key));
        }
        return std::nullopt;
    }
    if (!request[key].is_string()) {
        bad(fmt::format("/{}: {} is not a string", key, shown(request[key])));
    }
    return request[key].get<std::string>();
}

RrteQuery parse_rrte_query(const json& request, const ServiceLimits& limits) {
    check_fields(request,
                 {"run", "grid", "window", "pairs", "normalize", "time_norm", "min_particles"});
    RrteQuery q;
    q.run = *string_field(request, "run", true);
    if (request.contains("grid")) {
        const json& g = request["grid"];
        const json list = g.is_array() ? g : json::array({g});
        if (list.empty()) {
            bad("/grid: empty list; allowed: one or more grids");
        }
        if (list.size() > limits.max_grids) {
            too_large(
                fmt::format("/grid: {} grids; allowed: at most {}", list.size(), limits.max_grids));
        }
        for (std::size_t k = 0; k < list.size(); ++k) {
            q.grids.push_back(grid_of(list[k], fmt::format("/grid/{}", k), limits));
        }
    } else {
        q.grids.push_back(GridSpec{});
    }
    q.windows = windows_of(request, limits);
    if (request.contains("pairs")) {
        const json& p = request["pairs"];
        if (p.is_string()) {
            q.pairs = p.get<std::string>();
        } else if (p.is_array() && !p.empty() && p.size() <= 256) {
            std::string list;
            for (const auto& name : p) {
                if (!name.is_string()) {
                    bad(fmt::format("/pairs: {} is not a pair name", shown(name)));
                }
                if (!list.empty()) {
                    list.push_back(',');
                }
                list.append(name.get_ref<const std::string&>());
            }
            q.pairs = list;
        } else {
            bad(fmt::format("/pairs: {}; allowed: [\"abrasive-media\", ...], a comma list or "
                            "\"all\"",
                            shown(p)));
        }
    }
    try {
        if (auto n = string_field(request, "normalize", false)) {
            q.rrte.normalize = parse_normalize(*n, "/normalize");
        }
        if (auto t = string_field(request, "time_norm", false)) {
            q.rrte.time_norm = parse_time_norm(*t, "/time_norm");
        }
    } catch (const ConfigError& e) {
        bad(e.what());
    }
    if (request.contains("min_particles")) {
        q.rrte.min_particles = number(request["min_particles"], "/min_particles");
        if (!(q.rrte.min_particles > 0.0)) {
            bad(fmt::format("/min_particles: {}; allowed: > 0", q.rrte.min_particles));
        }
    }
    return q;
}

SiQuery parse_si_query(const json& request, const ServiceLimits& limits) {
    check_fields(request,
                 {"run", "grid", "window", "method", "repeats", "seed", "mix_zero", "profile"});
    SiQuery q;
    q.run = *string_field(request, "run", true);
    if (request.contains("grid")) {
        q.acnn.grid = grid_of(request["grid"], "/grid", limits);
    }
    q.windows = windows_of(request, limits);
    if (auto m = string_field(request, "method", false)) {
        if (*m == "r1") {
            q.acnn.method = AcnnMethod::r1;
        } else if (*m == "r2") {
            q.acnn.method = AcnnMethod::r2;
        } else {
            bad(fmt::format("/method: \"{}\"; allowed: \"r1\", \"r2\"", m->substr(0, 40)));
        }
    }
    if (request.contains("repeats")) {
        q.acnn.repeats = int_in(request["repeats"], "/repeats", 1, limits.max_repeats);
    }
    if (request.contains("seed")) {
        const json& s = request["seed"];
        if (!s.is_number_unsigned() && !(s.is_number_integer() && s.get<std::int64_t>() >= 0)) {
            bad(fmt::format("/seed: {}; allowed: an integer >= 0", shown(s)));
        }
        q.acnn.seed = s.get<std::uint64_t>();
    }
    for (const char* key : {"mix_zero", "profile"}) {
        if (request.contains(key)) {
            if (!request[key].is_boolean()) {
                bad(fmt::format("/{}: {} is not true or false", key, shown(request[key])));
            }
            (std::string_view(key) == "profile" ? q.profile : q.acnn.mix_zero) =
                request[key].get<bool>();
        }
    }
    return q;
}

void check_grid_cells(const std::vector<Grid>& grids, std::size_t windows,
                      const ServiceLimits& limits) {
    std::int64_t total = 0;
    for (const auto& g : grids) {
        const std::int64_t cells = g.cell_count();
        if (cells > limits.max_grid_cells) {
            too_large(fmt::format("grid {} has {} cells; allowed: at most {}", g.spec().label(),
                                  cells, limits.max_grid_cells));
        }
        total += cells * static_cast<std::int64_t>(windows);
    }
    if (total > limits.max_total_cells) {
        too_large(fmt::format("{} cells over all grids x {} windows; allowed: at most {}", total,
                              windows, limits.max_total_cells));
    }
}

} // namespace drumbeat::analyzer
