#pragma once
// The soil-water retention (SWRC) test on a pore network: suction-controlled drying and wetting
// of a sphere packing's pore network (model-brief §1–2, §8 D5/D10–D12). Air enters from the air
// reservoir (top platen by default), water leaves through the water reservoir (bottom platen),
// the sides are impermeable; S_r is counted over the interior pores.
//
// Paths: `events` gives the exact staircase of the primary drainage curve (every pore change at
// the suction it needs), optionally followed by the event-driven main wetting curve back to s = 0;
// `steps` applies a list of suctions in order (any path: drying, wetting, scanning curves).
#include "dempnm/core/parameters.hpp"
#include "dempnm/core/types.hpp"
#include "dempnm/lab/swrc_analysis.hpp"
#include "dempnm/pnm/invasion.hpp"
#include "dempnm/pnm/network.hpp"

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace dempnm::lab {

/// The case-file schema of `dempnm swrc` (sections packing, specimen, fluid, network, reservoir,
/// invasion, saturation, path, output).
std::vector<ParamSpec> swrc_schema();

/// Resolved, validated settings of an SWRC test.
struct SwrcSettings {
    std::string packing_file;
    bool specimen_given = false; ///< false: the spheres' bounding box, six walls
    pnm::Specimen specimen;
    pnm::NetworkOptions network;
    std::uint8_t air_faces = 0;   ///< BoundaryFace bits of the air reservoir
    std::uint8_t water_faces = 0; ///< BoundaryFace bits of the water reservoir
    bool trapping = true;
    double pore_body_factor = 1.0; ///< f in P_body = f γ cos θ / R_b
    bool drainage_pore_body_check = false;
    bool include_boundary_pores = false;
    bool events = true;
    std::vector<double> suctions; ///< steps mode, in order [Pa]
    bool imbibition = false;
    int vtk_steps = 10;
};

/// Settings from a parameter set of swrc_schema(); throws InputError naming the key and the value
/// for a malformed box, cylinder, suction list or reservoir, or for inconsistent choices.
SwrcSettings swrc_settings(const ParamSet& params);

/// Reservoir faces from "top", "bottom", "sides" (or "lateral"), "x_min" … "z_max", "none",
/// joined by '+' or ','; `key` names the parameter in errors.
std::uint8_t parse_faces(const std::string& text, int axis, const std::string& key);

/// The invasion graph of a network with the settings' reservoirs and pore-body thresholds
/// (P_imb = min(f γ cosθ / R_b, the smallest P_e of the pore's throats)); `counted` receives the
/// pores that count in S_r.
pnm::InvasionNetwork invasion_network(const pnm::PoreNetwork& network, const SwrcSettings& settings,
                                      std::vector<std::uint8_t>& counted);

/// One point of the curve: the state after a suction step (or after an event-driven jump).
struct SwrcPoint {
    double suction = 0.0;                  ///< [Pa]
    double degree_of_saturation = 1.0;     ///< over the counted pores
    double degree_of_saturation_all = 1.0; ///< over all pores, boundary pores included
    bool drying = true;                    ///< branch
    int cycle = 1;                         ///< drying–wetting cycle, from 1
    std::size_t step = 0;
    std::size_t air_pores = 0;
};

/// The state of every pore and throat at one suction, for the ParaView series.
struct SwrcSnapshot {
    double suction = 0.0;
    bool drying = true;
    double degree_of_saturation = 1.0;
    std::vector<pnm::PoreState> pores;
    std::vector<std::uint8_t> throats_invaded;
};

struct SwrcAnalysis {
    TangentConstruction tangent;
    VanGenuchtenFit van_genuchten;
    double suction_at_sr_095 = 0.0;   ///< [Pa], NaN if S_r stays above 0.95
    double residual_saturation = 0.0; ///< S_r at the end of the first drying branch
    double max_drying_suction = 0.0;  ///< [Pa]
};

struct SwrcTimings {
    double triangulation = 0.0, geometry = 0.0, invasion = 0.0, snapshots = 0.0, analysis = 0.0,
           output = 0.0, total = 0.0;
};

struct SwrcResult {
    pnm::PoreNetwork network;
    std::vector<std::uint8_t> counted;
    pnm::InvasionNetwork invasion;
    std::vector<SwrcPoint> curve;
    std::vector<pnm::PoreState> final_pores;
    std::vector<std::uint8_t> final_throats_invaded;
    std::vector<double> pore_drainage_suction;
    std::vector<Index> pore_entry_throat;
    std::vector<SwrcSnapshot> snapshots;
    SwrcAnalysis analysis;
    SwrcTimings timings;
};

/// Suctions closer than this fraction of the larger are one suction on the curve: entry
/// pressures of throats with the same radius that differ only by rounding (~1e-16) merge, and
/// swrc.csv (10 significant digits) never holds two rows that print the same suction.
inline constexpr double same_suction_tolerance = 1e-9;
bool same_suction(double a, double b);

/// Curve points from invasion events, starting at `start` (the point before them): one point
/// per distinct suction (same_suction; the state after every event at that suction); events at
/// the suction of the curve's last point of the same branch update that point. `water` and `water_all`
/// are the water volumes before the events (counted pores, all pores); they are updated.
void append_event_points(std::span<const pnm::InvasionEvent> events, bool drying,
                         std::span<const double> pore_volume, std::span<const std::uint8_t> counted,
                         double counted_volume, double total_volume, double& water,
                         double& water_all, std::size_t& air_pores, SwrcPoint start,
                         std::vector<SwrcPoint>& curve);

/// Run the test on the spheres. Throws InputError for bad input.
SwrcResult run_swrc(std::span<const Vec3> centres, std::span<const double> radii,
                    const SwrcSettings& settings);

/// Analysis of the first drying branch of a curve (event staircase or steps).
SwrcAnalysis analyse_drying(std::span<const SwrcPoint> curve, bool staircase);

/// Write swrc.csv, summary.json, pores.csv, throats.csv and the ParaView series (pores.pvd,
/// throats.pvd) into `out` (created if needed). Every file is written atomically.
/// `centres` are the spheres' (the pore tetrahedra's vertices).
void write_swrc_results(const SwrcResult& result, const SwrcSettings& settings,
                        const ParamSet& params, const std::filesystem::path& out,
                        std::span<const Vec3> centres);

} // namespace dempnm::lab
