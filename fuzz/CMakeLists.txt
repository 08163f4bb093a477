# libFuzzer targets (fuzz/README.md): built only with -DDEMPNM_BUILD_FUZZ=ON and clang.
add_executable(fuzz_packing_csv fuzz_packing_csv.cpp)
target_link_libraries(fuzz_packing_csv PRIVATE dempnm_io)
add_executable(fuzz_case_toml fuzz_case_toml.cpp)
target_link_libraries(fuzz_case_toml PRIVATE dempnm_lab)
foreach(target fuzz_packing_csv fuzz_case_toml)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    dempnm_set_warnings(${target})
endforeach()
