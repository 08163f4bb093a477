// The case of `dempnm localisation`: the settings of the local strain and the band search.
#include "dempnm/lab/localisation.hpp"

namespace dempnm::lab {

std::vector<ParamSpec> localisation_schema() {
    const LocalisationParams d;
    return {
        number_param("localisation.radius", "mean diameters", d.neighbour_diameters, 1.0, 10.0,
                     "neighbourhood radius R of the local strain (--radius)"),
        number_param("localisation.window", "mean diameters", d.band.window_diameters, 1.0, 100.0,
                     "band width searched along each plane's normal (--window)"),
        number_param("localisation.critical_window", "-", d.critical_window, 1e-4, 1.0,
                     "axial strain of the last interval, the critical-state window "
                     "(--critical-window)"),
    };
}

LocalisationParams localisation_params(const ParamSet& p) {
    LocalisationParams out;
    out.neighbour_diameters = p.number("localisation.radius");
    out.band.window_diameters = p.number("localisation.window");
    out.critical_window = p.number("localisation.critical_window");
    return out;
}

} // namespace dempnm::lab
