/// drumbeat-analyze info|rrte|si|lacey|spectrum|timeseries|compare RUN.h5 [options];
/// repack IN OUT --compression NAME
/// drumbeat-analyze live --connect ENDPOINT [options]; serve --bind ENDPOINT --data-dir DIR
/// (docs/DESIGN.md §7, docs/ANALYZER_CLI.md).
/// Exit codes: 0 success; 2 bad input — options, missing or non-HDF5 files, files of another
/// schema version, corrupt files, windows outside the run, unknown pair names, outputs that
/// cannot be written — with one line "drumbeat-analyze: error: …" on stderr; 1 anything else
/// (and `live` on a stream that was not whole, after writing its result).
#include "commands.hpp"
#include "drumbeat/schema/error.hpp"

#include <exception>
#include <iostream>
#include <string>

namespace {

using drumbeat::one_line;

int fail(int code, const std::string& message) {
    std::cerr << "drumbeat-analyze: error: " << one_line(message) << "\n";
    return code;
}

} // namespace

int main(int argc, char** argv) {
    namespace cmd = drumbeat::analyzer::app;
    CLI::App app{"drumbeat-analyze: RRTE maps, segregation and energy spectra of drumbeat runs "
                 "(docs/ANALYZER_CLI.md)"};
    app.require_subcommand(1);
    app.set_help_all_flag("--help-all", "help of every subcommand");
    cmd::add_info_command(app);
    cmd::add_rrte_command(app);
    cmd::add_si_command(app);
    cmd::add_lacey_command(app);
    cmd::add_spectrum_command(app);
    cmd::add_timeseries_command(app);
    cmd::add_repose_command(app);
    cmd::add_compare_command(app);
    cmd::add_repack_command(app);
    cmd::add_live_command(app);
    cmd::add_serve_command(app);
    cmd::add_import_command(app);
    if (argc > 1 && argv[1][0] != '-') {
        std::string names;
        bool known = false;
        for (const auto* sub : app.get_subcommands({})) {
            names += (names.empty() ? "" : ", ") + sub->get_name();
            known = known || sub->get_name() == argv[1];
        }
        if (!known) {
            return fail(2, "unknown subcommand '" + std::string(argv[1]) + "'; allowed: " + names);
        }
    }
    try {
        app.parse(argc, argv);
        return 0;
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) {
            return app.exit(e); // --help
        }
        return fail(2, e.what());
    } catch (const drumbeat::ConfigError& e) {
        return fail(2, e.what());
    } catch (const drumbeat::IoError& e) {
        return fail(2, e.what());
    } catch (const drumbeat::SchemaMismatch& e) {
        return fail(2, e.what());
    } catch (const std::exception& e) {
        return fail(1, e.what());
    }
}
