/// drumbeat-analyze repose: the dynamic angle of repose of the bed per frame
/// (ReposeAngleEstimator).
#include "analyze_options.hpp"
#include "commands.hpp"
#include "drumbeat/analyzer/particle_groups.hpp"
#include "drumbeat/analyzer/repose_angle.hpp"

#include <fmt/format.h>
#include <memory>
#include <sstream>

namespace drumbeat::analyzer::app {

namespace {

struct ReposeArgs {
    std::string run;
    AnalysisOptions options;
    ReposeOptions repose;
};

void run_repose(const ReposeArgs& a) {
    const auto format =
        parse_format(a.options.format, {OutputFormat::json, OutputFormat::csv, OutputFormat::h5});
    const auto src = open_run(a.run);
    const auto& meta = src.meta();
    const ParticleGroups groups(meta);
    const ReposeAngleEstimator estimator(meta.drum_diameter, meta.drum_length, groups, a.repose);
    std::vector<ReposeAngle> angles;
    for (const auto k : selected_frames(src, a.options)) {
        angles.push_back(estimator.measure(src.reader().read_frame(k)));
    }
    if (format == OutputFormat::csv) {
        std::ostringstream csv;
        csv << "time,particles,centroid_deg,surface_deg,surface_columns\n";
        for (const auto& r : angles) {
            csv << fmt::format("{:.17g},{},{},{},{}\n", r.time, r.particles, csv_value(r.centroid),
                               csv_value(r.surface), r.surface_columns);
        }
        emit(csv.str(), a.options.out);
        return;
    }
    auto j = to_json(angles);
    j["run"] = meta.run_id;
    j["drum_speed"] = meta.drum_speed;
    j["sign"] = "positive: the surface rises towards +x (drum turning counter-clockwise about +z)";
    j["complete"] = src.reader().complete();
    emit_result(j, format, a.options.out);
}

} // namespace

void add_repose_command(CLI::App& app) {
    auto a = std::make_shared<ReposeArgs>();
    auto* sub = app.add_subcommand("repose", "dynamic angle of repose per frame: centroid and "
                                             "surface-fit estimators (degrees)");
    sub->add_option("run", a->run, "run file (HDF5)")->required();
    sub->add_option("--z-lo", a->repose.z_lo_fraction,
                    "lowest axial position used, fraction of L (default 0.1)");
    sub->add_option("--z-hi", a->repose.z_hi_fraction,
                    "highest axial position used, fraction of L (default 0.9)");
    sub->add_option("--column-width", a->repose.column_width,
                    "surface-fit column width in m (default 2 x the largest diameter)");
    sub->add_option("--wall-margin", a->repose.wall_margin,
                    "surface points this close to the wall are dropped, m (default 2 x the "
                    "largest diameter)");
    add_common_options(*sub, a->options, opt::window | opt::output, "json|csv|h5");
    sub->callback([a] { run_repose(*a); });
}

} // namespace drumbeat::analyzer::app
