// fg-fit's flags beyond the fit's own: the partition refinement after the fit, and how the
// cloud's enclosure (mesh faces, cover hexagons, points) is chosen (main.cpp runs the fit).
#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include "envelope/fit/fit_envelope.hpp"
#include "formats/ply.hpp"
#include "formats/ply_metadata.hpp"

namespace fg::fit_tool {

// --refine, --shift, --merge-split into fo, with the tool's defaults (refine 10, shift 3: on by
// default in the tool, off in the library's options; docs/envelope.md).
void add_refine_options(CLI::App& app, FitEnvelopeOptions& fo);

// --effort LEVEL (quick | default | thorough) into `effort`; apply_effort sets fo's refinement,
// evaluations per search step, search-step tolerance and smallest move gain for the level, except
// --refine, --shift and --evaluations where the user gave them. InputError for another level.
void add_effort_option(CLI::App& app, std::string& effort);
void apply_effort(const CLI::App& app, const std::string& effort, FitEnvelopeOptions& fo);

// The enclosure of the cloud into fo: its faces (a mesh cloud: every triangle enclosed exactly),
// else its cover_radius unless no_cover, else the points alone. Returns whether the points-only
// warning is due (said by the caller once the run succeeded). InputError for a cloud with both
// faces and a cover_radius, and for an unassigned (-1) label.
bool choose_enclosure(const PointCloud& cloud, const CloudMetadata& meta, bool no_cover, const std::string& name,
                      FitEnvelopeOptions& fo);

}  // namespace fg::fit_tool
