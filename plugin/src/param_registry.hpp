// param_registry.hpp — every parameter of the plugin in one table: its name,
// the struct member it sets, type, range, group and help. The defaults are
// the members' initial values (core's structs), so core and plugin have one
// set of defaults. set_param, get_param, the ABI's parameter table and the
// log's settings lines are all made from this table.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "aerostab/analyzer.hpp"
#include "aerostab/neighbour_fill.hpp"
#include "aerostab/render_plan.hpp"
#include "aerostab_plugin.h"

namespace aerostab::plugin {

// Everything an instance can be set to: core's parameters plus the few that
// only the plugin uses.
struct Settings {
    AnalysisParams analysis;  // pass 1 (analysis.detect_objects follows `detect`)
    RenderParams render;      // pass 2
    FillParams fill;          // pass 2 with border=fill
    std::string log;          // the log path
    std::string path_csv;     // pass 2: write the render plan here (path_csv.hpp), if set
    std::string detect = "integrated";  // none | integrated | after
    std::string detect_registration = "identity";
    std::string interpolation = "bilinear";
    bool draw_tracks = false;

    // The analysis parameters as pass 1 uses them (detect_objects from `detect`).
    AnalysisParams analysis_params() const;
    int interpolation_flag() const;  // cv::INTER_*
};

int param_count();
// The ABI's description of parameter `index` (0 .. param_count()-1), or nullptr.
const aerostab_param_info* param_info(int index);
// "common" for the few settings most people touch, else the group it belongs to
// (analysis, motion, objects, tracks, render, output); nullptr for a bad index.
const char* param_group(int index);
bool has_param(const std::string& name);

// Checks value against the parameter's type and range and stores it in s.
// Returns an error message, or "" on success (s unchanged on error).
std::string set_param(Settings& s, const std::string& name, const std::string& value);
// The current value as text (the form set_param accepts); false for an unknown name.
bool get_param(const Settings& s, const std::string& name, std::string& value);
// name/value of every parameter pass 1 depends on, in table order: what a log records.
std::vector<std::pair<std::string, std::string>> analysis_settings(const Settings& s);

}  // namespace aerostab::plugin
