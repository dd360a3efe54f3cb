#pragma once
/// @file check_report.hpp
/// The table `drumbeat-sim --check` prints: derived figures of a scene (SceneFigures).
#include "drumbeat/schema/scene.hpp"
#include "drumbeat/schema/scene_figures.hpp"

#include <string>

namespace drumbeat::sim::app {

void print_check(const std::string& file, const schema::Scene& scene,
                 const schema::SceneFigures& figures);

/// A value with an SI prefix: si(1.2e-5, "s") = "12 µs".
std::string si(double v, const char* unit);

} // namespace drumbeat::sim::app
