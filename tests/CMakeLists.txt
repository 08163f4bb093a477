find_package(GTest REQUIRED)
include(GoogleTest)

# tests/unit/<layer>/*_test.cpp: one executable per layer, label "unit". The core and dem tests
# link their own layer only, so that they build (e.g. in CI's portable configuration) without
# CGAL and the layers above; the others still link the whole library.
foreach(layer core dem pnm coupling io lab)
    file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${layer}/*_test.cpp)
    if(_tests)
        add_executable(unit_${layer}_tests ${_tests})
        if(layer STREQUAL "core" OR layer STREQUAL "dem")
            set(_under_test dempnm_${layer})
        else()
            set(_under_test dempnm_lab)
        endif()
        target_link_libraries(unit_${layer}_tests PRIVATE ${_under_test} GTest::gtest_main)
        target_compile_definitions(unit_${layer}_tests PRIVATE
            DEMPNM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
        dempnm_set_warnings(unit_${layer}_tests)
        gtest_discover_tests(unit_${layer}_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60
            ENVIRONMENT OMP_WAIT_POLICY=passive)
    endif()
endforeach()

# tests/regression/*_test.cpp: small end-to-end runs checking physical targets, label "regression".
file(GLOB _reg CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regression/*_test.cpp)
if(_reg)
    add_executable(regression_tests ${_reg})
    target_link_libraries(regression_tests PRIVATE dempnm_lab GTest::gtest_main)
    target_compile_definitions(regression_tests PRIVATE
        DEMPNM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
    dempnm_set_warnings(regression_tests)
    # Waiting threads yield (as dempnm itself does, apps/dempnm/main.cpp): on a shared machine a
    # spinning OpenMP thread slows the two-thread runs of the thread-count tests several-fold.
    gtest_discover_tests(regression_tests PROPERTIES LABELS regression DISCOVERY_TIMEOUT 60
        ENVIRONMENT OMP_WAIT_POLICY=passive)
endif()

# tests/cli/*.sh: the executable end to end, label "integration".
file(GLOB _cli CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${_cli})
    get_filename_component(_name ${script} NAME_WE)
    add_test(NAME cli_${_name} COMMAND bash ${script} $<TARGET_FILE:dempnm>)
    set_tests_properties(cli_${_name} PROPERTIES LABELS integration)
endforeach()

# tests/python/test_*.py: the Python module against the CLI (pytest, Debian's python3-pytest),
# label "python"; only where the module is built (python/CMakeLists.txt).
if(DEMPNM_PYTHON_MODULE)
    add_test(NAME python_api
        COMMAND ${DEMPNM_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python_api PROPERTIES LABELS python
        ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;OMP_WAIT_POLICY=passive")
endif()
