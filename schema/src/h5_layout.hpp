#pragma once
/// @file h5_layout.hpp
/// Names of the run-file layout, schema v1 (docs/DESIGN.md §3, §7; docs/HDF5_LAYOUT.md). Shared by
/// RunFileWriter and RunFileReader so the two cannot drift apart.
namespace drumbeat::schema::h5_layout {

// /meta: attributes, then datasets and the species group.
inline constexpr const char* kMeta = "/meta";
inline constexpr const char* kSchemaVersion = "schema_version"; ///< u4
inline constexpr const char* kRunId = "run_id";                 ///< string
inline constexpr const char* kSoftwareVersion = "software_version";
inline constexpr const char* kSeed = "seed";                        ///< u8
inline constexpr const char* kDrumDiameter = "drum_diameter";       ///< f8, m
inline constexpr const char* kDrumLength = "drum_length";           ///< f8, m
inline constexpr const char* kDrumSpeed = "drum_speed";             ///< f8, rad/s
inline constexpr const char* kFrameInterval = "frame_interval";     ///< f8, s
inline constexpr const char* kSegmentInterval = "segment_interval"; ///< f8, s
inline constexpr const char* kComplete = "complete";                ///< u1, 1 after close()
inline constexpr const char* kEndTime = "end_time";                 ///< f8, s
inline constexpr const char* kStopReason = "stop_reason";           ///< string, why not complete
inline constexpr const char* kEventCount = "event_count";           ///< u8
inline constexpr const char* kFrameCount = "frame_count";           ///< u8
inline constexpr const char* kLedgerCount = "ledger_count";         ///< u8
inline constexpr const char* kScene = "scene";                      ///< /meta/scene, string
inline constexpr const char* kPairs = "pairs";                      ///< /meta/pairs, string[n]
inline constexpr const char* kPairFirst = "first";                  ///< attribute of pairs, i4[n]
inline constexpr const char* kPairSecond = "second";                ///< i4[n], −1 = wall
inline constexpr const char* kSpecies = "species";                  ///< /meta/species group

// /meta/species columns (one row per species, scene order).
inline constexpr const char* kSpeciesName = "name";
inline constexpr const char* kSpeciesRole = "role";
inline constexpr const char* kSpeciesMaterial = "material";
inline constexpr const char* kSpeciesDiameter = "diameter"; ///< f8, m
inline constexpr const char* kSpeciesDensity = "density";   ///< f8, kg/m³

// /particles
inline constexpr const char* kParticles = "/particles";
inline constexpr const char* kParticleSpecies = "species"; ///< u1[N]
inline constexpr const char* kParticleRadius = "radius";   ///< f4[N], m

// /events columns and the time index.
inline constexpr const char* kEvents = "/events";
inline constexpr const char* kTime = "time";
inline constexpr const char* kPosition = "position";
inline constexpr const char* kPair = "pair";
inline constexpr const char* kEnergy = "energy";
inline constexpr const char* kEnergyNormal = "energy_normal";
inline constexpr const char* kEnergyTangential = "energy_tangential";
inline constexpr const char* kEnergyRolling = "energy_rolling";
inline constexpr const char* kImpactSpeed = "impact_speed";
inline constexpr const char* kKind = "kind";
inline constexpr const char* kIds = "ids";
inline constexpr const char* kIndexTime = "index_time";     ///< f8: time of row j·K
inline constexpr const char* kIndexRow = "index_row";       ///< u8: j·K
inline constexpr const char* kIndexStride = "index_stride"; ///< u8 attribute of /events: K
inline constexpr const char* kChunkRows = "chunk_rows";     ///< u8 attribute of /events
/// Only in a compressed file that is being written (or was cut by a kill): the rows after the
/// last whole chunk, one uncompressed dataset per event column (docs/HDF5_LAYOUT.md).
inline constexpr const char* kEventsTail = "/events_tail";

// /frames
inline constexpr const char* kFrames = "/frames";
inline constexpr const char* kVelocity = "velocity";

// /ledger: one f8 column per kLedgerColumns entry.
inline constexpr const char* kLedger = "/ledger";

} // namespace drumbeat::schema::h5_layout
