#pragma once
// The outputs of a campaign (issue 19), all functions of the CampaignResult only, so they are
// byte-identical whatever executed it:
//   table.csv     one row per (point, controller) in point order: the point, the law, the axis
//                 values, the scenario hash, the outcome and the metrics (point_result.h);
//   boundary.csv  one row per bracket of the existence boundary (where asked);
//   summary.txt   counts per outcome and law, the boundary, the first errors of invalid points;
//   maps/         for the two map axes and each law: the outcome and each chosen metric (svg, png).
#include <string>

#include "hinfcon/analysis/campaign/run.h"

namespace hinfcon::campaign {

std::string table_csv(const CampaignSpec& spec, const CampaignResult& r);
std::string boundary_csv(const CampaignSpec& spec, const CampaignResult& r);
std::string summary_text(const CampaignSpec& spec, const CampaignResult& r);

// Writes DIR/maps/<law>-outcome.{svg,png} and DIR/maps/<law>-<metric>.{svg,png}; nothing when the
// campaign has no [map]. Returns the files written, relative to DIR.
std::vector<std::string> draw_maps(const CampaignSpec& spec, const CampaignResult& r,
                                   const std::string& dir);

// Writes table.csv, boundary.csv (with [boundary]), summary.txt and the maps into DIR.
void write_outputs(const CampaignSpec& spec, const CampaignResult& r, const std::string& dir);

}  // namespace hinfcon::campaign
