# One library per layer (docs/architecture.md). target_link_libraries enforces who may use whom:
# a lower layer never links a higher one.
dempnm_add_layer(dempnm_core core)
target_link_libraries(dempnm_core PUBLIC Eigen3::Eigen fmt::fmt OpenMP::OpenMP_CXX)

dempnm_add_layer(dempnm_dem dem)
target_link_libraries(dempnm_dem PUBLIC dempnm_core)
# The kernels are vectorised; without contraction to FMA a pair's arithmetic is the same in a
# vector lane and in the scalar remainder loop, so results do not depend on the thread count.
target_compile_options(dempnm_dem PRIVATE -ffp-contract=off -fno-math-errno)

# pnm knows nothing of forces: it links core only. CGAL is included by triangulation.cpp alone.
dempnm_add_layer(dempnm_pnm pnm)
target_link_libraries(dempnm_pnm PUBLIC dempnm_core PRIVATE CGAL::CGAL)

# io reads and writes the data types of the layers below it.
dempnm_add_layer(dempnm_io io)
target_link_libraries(dempnm_io PUBLIC dempnm_dem dempnm_pnm tomlplusplus::tomlplusplus)

# coupling is the only place where water (pnm) and forces (dem) meet.
dempnm_add_layer(dempnm_coupling coupling)
target_link_libraries(dempnm_coupling PUBLIC dempnm_dem dempnm_pnm)

dempnm_add_layer(dempnm_lab lab)
target_link_libraries(dempnm_lab PUBLIC dempnm_coupling dempnm_io)
# lab/process.cpp finds the plot scripts in the source tree when they are not installed.
target_compile_definitions(dempnm_lab PRIVATE DEMPNM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
