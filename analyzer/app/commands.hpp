#pragma once
/// @file commands.hpp
/// The subcommands of drumbeat-analyze. Each `add_*_command` registers one CLI11 subcommand whose
/// callback does the work; errors are thrown (ConfigError/IoError/SchemaMismatch → exit 2) and
/// mapped to exit codes in drumbeat_analyze.cpp.
#include <CLI/CLI.hpp>

namespace drumbeat::analyzer::app {

// File analyses (drumbeat_analyze_file.cpp and friends).
void add_info_command(CLI::App& app);
void add_rrte_command(CLI::App& app);
void add_si_command(CLI::App& app);
void add_lacey_command(CLI::App& app);
void add_spectrum_command(CLI::App& app);
void add_timeseries_command(CLI::App& app);
void add_repose_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_repack_command(CLI::App& app); // analyze_repack_command.cpp
// Streams and the service (analyze_live.cpp, analyze_serve.cpp).
void add_live_command(CLI::App& app);
void add_serve_command(CLI::App& app);
// Runs from other solvers (analyze_import.cpp).
void add_import_command(CLI::App& app);

} // namespace drumbeat::analyzer::app
