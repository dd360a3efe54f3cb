#include "drumbeat/schema/compression.hpp"

#include "drumbeat/schema/error.hpp"
#include "h5_filters.hpp"
#include "h5_io.hpp"

#include <array>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace drumbeat::schema {

namespace {

constexpr std::array<std::string_view, 7> kNames = {
    "none", "deflate", "lz4", "shuffle-lz4", "blosc-lz4", "blosc-bitshuffle-lz4", "blosc-zstd"};

// Every filter is optional: a chunk it cannot shrink (Blosc gives up on small or random data) is
// stored as it is, marked so in the chunk index, instead of failing the write.
// Blosc's client values: [0..3] are filled in by the filter's set_local (versions, type size,
// chunk bytes); [4] level 0–9, [5] shuffle (0 none, 1 byte, 2 bit), [6] codec (1 lz4, 5 zstd).
constexpr unsigned kBloscByteShuffle = 1;
constexpr unsigned kBloscBitShuffle = 2;
constexpr unsigned kBloscLz4 = 1;
constexpr unsigned kBloscZstd = 5;

void set_blosc(hid_t dcpl, unsigned level, unsigned shuffle, unsigned codec,
               const std::string& where) {
    const std::array<unsigned, 7> values{0, 0, 0, 0, level, shuffle, codec};
    h5_check(H5Pset_filter(dcpl, kFilterBlosc, H5Z_FLAG_OPTIONAL, values.size(), values.data()),
             "H5Pset_filter (blosc)", where);
}

/// Empty if filter `id` can encode; otherwise why not.
std::string filter_unavailable(H5Z_filter_t id, std::string_view what) {
    h5_quiet_errors();
    const htri_t avail = H5Zfilter_avail(id);
    unsigned flags = 0;
    if (avail > 0 && H5Zget_filter_info(id, &flags) >= 0 &&
        (flags & H5Z_FILTER_CONFIG_ENCODE_ENABLED) != 0) {
        return {};
    }
    h5_error_detail(); // clears the stack
    return fmt::format("the HDF5 filter {} ({}) is not available for writing: install its plugin "
                       "(Debian: {}) or point HDF5_PLUGIN_PATH at it",
                       id, what,
                       id == kFilterLz4 ? "hdf5-filter-plugin" : "hdf5-filter-plugin-blosc-serial");
}

} // namespace

std::string_view compression_name(Compression c) {
    return kNames.at(static_cast<std::size_t>(c));
}

std::optional<Compression> parse_compression(std::string_view name) {
    for (std::size_t k = 0; k < kNames.size(); ++k) {
        if (kNames[k] == name) {
            return static_cast<Compression>(k);
        }
    }
    return std::nullopt;
}

std::vector<std::string> compression_names() {
    return {kNames.begin(), kNames.end()};
}

std::string compression_unavailable(Compression c) {
    switch (c) {
    case Compression::none:
    case Compression::deflate:
        return {};
    case Compression::lz4:
    case Compression::shuffle_lz4:
        return filter_unavailable(kFilterLz4, "LZ4");
    case Compression::blosc_lz4:
    case Compression::blosc_bitshuffle_lz4:
    case Compression::blosc_zstd:
        return filter_unavailable(kFilterBlosc, "Blosc");
    }
    return "unknown compression";
}

std::string compression_problem(std::string_view name) {
    const auto c = parse_compression(name);
    if (!c) {
        return fmt::format("unknown compression \"{}\"; allowed: {}", name,
                           fmt::join(kNames, ", "));
    }
    if (const std::string why = compression_unavailable(*c); !why.empty()) {
        return fmt::format("compression \"{}\": {}; allowed here: none, deflate, or a setting "
                           "whose plugin is installed",
                           name, why);
    }
    return {};
}

Compression checked_compression(std::string_view name, const std::string& pointer) {
    if (const std::string problem = compression_problem(name); !problem.empty()) {
        throw ConfigError(pointer, problem);
    }
    return *parse_compression(name);
}

Compression scene_compression(const std::string& scene_json) {
    constexpr const char* kPointer = "/output/compression";
    if (scene_json.empty()) {
        return kDefaultCompression;
    }
    const auto scene = nlohmann::json::parse(scene_json, nullptr, false);
    const nlohmann::json::json_pointer pointer(kPointer);
    if (scene.is_discarded() || !scene.is_object() || !scene.contains(pointer)) {
        return kDefaultCompression;
    }
    const auto& value = scene.at(pointer);
    if (!value.is_string()) {
        throw ConfigError(kPointer, fmt::format("expected a string, got {}; allowed: {}",
                                                value.dump(), fmt::join(kNames, ", ")));
    }
    return checked_compression(value.get<std::string>(), kPointer);
}

void h5_set_filters(hid_t dcpl, Compression c, const std::string& where) {
    switch (c) {
    case Compression::none:
        return;
    case Compression::deflate:
        h5_check(H5Pset_shuffle(dcpl), "H5Pset_shuffle", where);
        h5_check(H5Pset_deflate(dcpl, 1), "H5Pset_deflate", where);
        return;
    case Compression::shuffle_lz4:
        h5_check(H5Pset_shuffle(dcpl), "H5Pset_shuffle", where);
        [[fallthrough]];
    case Compression::lz4:
        // No client values: the plugin's default block (1 GiB) makes one LZ4 block per chunk.
        h5_check(H5Pset_filter(dcpl, kFilterLz4, H5Z_FLAG_OPTIONAL, 0, nullptr),
                 "H5Pset_filter (lz4)", where);
        return;
    case Compression::blosc_lz4:
        set_blosc(dcpl, 5, kBloscByteShuffle, kBloscLz4, where);
        return;
    case Compression::blosc_bitshuffle_lz4:
        set_blosc(dcpl, 5, kBloscBitShuffle, kBloscLz4, where);
        return;
    case Compression::blosc_zstd:
        set_blosc(dcpl, 3, kBloscByteShuffle, kBloscZstd, where);
        return;
    }
}

int h5_filter_count(hid_t dataset, const std::string& where) {
    const H5Handle dcpl = H5Handle::plist(H5Dget_create_plist(dataset), where);
    return h5_check(H5Pget_nfilters(dcpl.get()), "H5Pget_nfilters", where);
}

} // namespace drumbeat::schema
