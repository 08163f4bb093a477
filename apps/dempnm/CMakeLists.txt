file(GLOB _app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dempnm ${_app_srcs})
target_link_libraries(dempnm PRIVATE dempnm_lab CLI11::CLI11)
dempnm_set_warnings(dempnm)
