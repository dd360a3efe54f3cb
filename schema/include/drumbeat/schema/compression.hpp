#pragma once
/// @file compression.hpp
/// How a run file's event columns and frame arrays are compressed (scene key
/// `output.compression`, `drumbeat-record --compression`, `drumbeat-analyze repack`; the values
/// and their measured costs are in docs/SCENE_FORMAT.md and docs/PERFORMANCE.md).
///
///   none                  no filter (the layout of every file written before compression)
///   deflate               HDF5's built-in shuffle + deflate level 1 (always available)
///   lz4                   the LZ4 plugin (HDF5 filter 32004)
///   shuffle-lz4           HDF5's built-in byte shuffle, then the LZ4 plugin
///   blosc-lz4             the Blosc plugin (32001): byte shuffle + LZ4, level 5
///   blosc-bitshuffle-lz4  the Blosc plugin: bit shuffle + LZ4, level 5
///   blosc-zstd            the Blosc plugin: byte shuffle + Zstandard, level 3
///
/// Compression is lossless: a column reads back bit for bit whatever the setting. The filters
/// are recorded in each dataset, so readers need no setting, only the plugin (HDF5 loads it from
/// its plugin directory or HDF5_PLUGIN_PATH).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace drumbeat::schema {

enum class Compression : std::uint8_t {
    none,
    deflate,
    lz4,
    shuffle_lz4,
    blosc_lz4,
    blosc_bitshuffle_lz4,
    blosc_zstd,
};

/// The default of `output.compression` (docs/DECISIONS.md says why).
inline constexpr Compression kDefaultCompression = Compression::none;

/// The setting's name as written in scene files and on the command line ("shuffle-lz4").
[[nodiscard]] std::string_view compression_name(Compression c);
/// The setting named `name`, or nullopt.
[[nodiscard]] std::optional<Compression> parse_compression(std::string_view name);
/// Every name, in declaration order.
[[nodiscard]] std::vector<std::string> compression_names();
/// Empty when every filter of `c` can encode in this process; otherwise why not (the HDF5 filter
/// id that is missing and where HDF5 looks for plugins).
[[nodiscard]] std::string compression_unavailable(Compression c);
/// The setting a scene asks for: `/output/compression` of `scene_json` (the scene as run, as
/// stored in /meta/scene), or kDefaultCompression when the key or the scene is absent. Throws
/// ConfigError (pointer /output/compression) for an unknown name or one that cannot encode here.
[[nodiscard]] Compression scene_compression(const std::string& scene_json);
/// Empty when `name` is a known setting that can encode here; otherwise the message (the bad
/// value and what is allowed).
[[nodiscard]] std::string compression_problem(std::string_view name);
/// Throws ConfigError at `pointer` unless `name` is a known setting that can encode here.
[[nodiscard]] Compression checked_compression(std::string_view name, const std::string& pointer);

} // namespace drumbeat::schema
