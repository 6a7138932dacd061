// fg-fit's output: the envelope file of a fit (with the cloud's cluster metadata) and the run's
// messages on stderr.
#pragma once
#include <string>

#include "envelope/fit/fit_envelope.hpp"
#include "formats/envelope_json.hpp"
#include "formats/ply.hpp"
#include "formats/ply_metadata.hpp"

namespace fg::fit_tool {

// The envelope JSON record of r: one super-ellipsoid per cluster (label, faces), method_s as
// written by the user, alpha/normals/part_alphas from the cloud's cluster line, and the fit's
// thickness, cover radius, refinement and enclosure keys.
EnvelopeFile envelope_file(const FitEnvelopeResult& r, const FitEnvelopeOptions& fo, const CloudMetadata& meta,
                           const PointCloud& cloud, const std::string& method_s);

// -q/-v messages after a successful fit: the summary, and (-v, optimal) the volume after each step.
void report(const FitEnvelopeResult& r, const FitEnvelopeOptions& fo, const PointCloud& cloud,
            const std::string& name, const std::string& method_s);

}  // namespace fg::fit_tool
