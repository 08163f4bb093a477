# The Python module `dempnm` (python/dempnm: the API; dempnm_module.cpp: its native part, linking
# the CLI's commands), built into <build>/python/dempnm, so that
#   PYTHONPATH=build/release/python /usr/bin/python3 -c "import dempnm"
# works after the build. Debian's interpreter and pybind11 (apt-get install pybind11-dev
# python3-dev python3-numpy): without them the module is skipped and the rest builds as before.
option(DEMPNM_BUILD_PYTHON "Build the Python module (needs pybind11-dev and python3-dev)" ON)
if(NOT DEMPNM_BUILD_PYTHON)
    return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    # Debian's interpreter, the one with the Debian packages (not a pyenv python first on PATH)
    set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
    message(STATUS "dempnm: the Python module is not built (needs python3-dev and pybind11-dev: "
                   "apt-get install -y pybind11-dev python3-dev python3-numpy)")
    set(DEMPNM_PYTHON_MODULE OFF PARENT_SCOPE)
    return()
endif()
message(STATUS "dempnm: the Python module for ${Python3_EXECUTABLE} (pybind11 ${pybind11_VERSION})")
set(DEMPNM_PYTHON_MODULE ON PARENT_SCOPE)
set(DEMPNM_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)

set(_pkg ${CMAKE_BINARY_DIR}/python/dempnm)
# NO_EXTRAS: no link-time optimisation (the libraries are not LTO objects) and no stripping.
pybind11_add_module(dempnm_python MODULE NO_EXTRAS ${CMAKE_CURRENT_SOURCE_DIR}/dempnm_module.cpp)
set_target_properties(dempnm_python PROPERTIES CXX_VISIBILITY_PRESET hidden)
set_target_properties(dempnm_python PROPERTIES OUTPUT_NAME _dempnm LIBRARY_OUTPUT_DIRECTORY ${_pkg})
target_link_libraries(dempnm_python PRIVATE dempnm_cli)
dempnm_set_warnings(dempnm_python)
# A study starts `dempnm triaxial` for its tests: the executable built beside the module
# (DEMPNM_EXECUTABLE in the environment names another).
target_compile_definitions(dempnm_python PRIVATE DEMPNM_EXECUTABLE="$<TARGET_FILE:dempnm>")
add_dependencies(dempnm_python dempnm)

# The pure-Python part, copied next to the native module (configure_file reruns on a change).
file(GLOB _py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dempnm/*.py)
foreach(f ${_py})
    get_filename_component(_name ${f} NAME)
    configure_file(${f} ${_pkg}/${_name} COPYONLY)
endforeach()
