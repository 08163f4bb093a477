file(GLOB _app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dempnm ${_app_srcs})
target_link_libraries(dempnm PRIVATE dempnm_lab CLI11::CLI11)
dempnm_set_warnings(dempnm)
target_compile_definitions(dempnm PRIVATE DEMPNM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# `cmake --install`: the executable and its plot scripts (found relative to the executable, at
# <prefix>/share/dempnm/plot, before the source tree).
include(GNUInstallDirs)
install(TARGETS dempnm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
file(GLOB _plot_scripts CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/plot/*.py)
install(FILES ${_plot_scripts} DESTINATION ${CMAKE_INSTALL_DATADIR}/dempnm/plot)
