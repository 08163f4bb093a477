# Warnings for every dempnm target: on and clean.
function(dempnm_set_warnings target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

# One static library per layer; sources are the .cpp files of its folder and its subfolders (a
# concept with several files has a folder of its own, e.g. lab/study/).
function(dempnm_add_layer name folder)
    file(GLOB_RECURSE _srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/dempnm/${folder}/*.cpp)
    if(NOT _srcs)
        # A layer with no sources yet still gets its target, so the dependency table holds.
        file(WRITE ${CMAKE_BINARY_DIR}/empty_${name}.cpp "// empty layer\n")
        set(_srcs ${CMAKE_BINARY_DIR}/empty_${name}.cpp)
    endif()
    add_library(${name} STATIC ${_srcs})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
    dempnm_set_warnings(${name})
endfunction()
