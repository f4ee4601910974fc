#include "studies/kinds/optics/optics_summary.hpp"

#include <cmath>
#include <numbers>

namespace beamride::studies {

nlohmann::json optics_summary(const nlohmann::json& doc, const OpticsOutcome& out) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  const optics::TraceResult& tr = out.trace;
  const auto& src = tr.source.position;
  nlohmann::json j = {{"case", doc},
                      {"beam_energy_J", tr.beam_energy_J},
                      {"captured_fraction", tr.captured_fraction()},
                      {"deposited_J", tr.deposited_J},
                      {"unabsorbed_J", tr.unabsorbed_J},
                      {"missed_J", tr.missed_J},
                      {"shadowed_J", tr.shadowed_J},
                      {"escaped_J", tr.escaped_J},
                      {"rays", tr.rays},
                      {"rays_captured", tr.rays_captured},
                      {"trace_wall_s", out.trace_wall_s},
                      {"source",
                       {{"x_m", src.x()},
                        {"y_m", src.y()},
                        {"z_m", src.z()},
                        {"r_m", std::hypot(src.y(), src.z())},
                        {"azimuth_deg", tr.source.azimuth_rad / kDeg},
                        {"energy_density_Jm3", tr.source.energy_density_Jm3}}},
                      {"ring", nlohmann::json::array()}};
  for (const auto& s : tr.ring_sources)
    j["ring"].push_back({{"azimuth_deg", s.azimuth_rad / kDeg},
                         {"energy_J", s.energy_J},
                         {"source_r_m", std::hypot(s.position.y(), s.position.z())},
                         {"source_x_m", s.position.x()}});
  if (out.increment)
    j["increment"] = {{"dU_mps", out.increment->dU_mps},
                      {"dOmega_radps", out.increment->dOmega_radps},
                      {"calibration_K", out.calibration_K}};
  return j;
}

}  // namespace beamride::studies
