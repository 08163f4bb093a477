# The commands as a library (cli.hpp: every cmd_*.cpp file, everything but main.cpp), linked by the
# executable and by the Python module (python/), so that both run the same code.
file(GLOB _cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _cli_srcs ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(dempnm_cli STATIC ${_cli_srcs})
target_include_directories(dempnm_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dempnm_cli PUBLIC dempnm_lab CLI11::CLI11)
dempnm_set_warnings(dempnm_cli)

add_executable(dempnm main.cpp)
target_link_libraries(dempnm PRIVATE dempnm_cli)
dempnm_set_warnings(dempnm)

# `cmake --install`: the executable and its plot scripts (found relative to the executable, at
# <prefix>/share/dempnm/plot, before the source tree).
include(GNUInstallDirs)
install(TARGETS dempnm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
file(GLOB _plot_scripts CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/plot/*.py)
install(FILES ${_plot_scripts} DESTINATION ${CMAKE_INSTALL_DATADIR}/dempnm/plot)
