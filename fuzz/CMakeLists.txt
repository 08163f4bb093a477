# libFuzzer targets (fuzz/README.md): built only with -DDEMPNM_BUILD_FUZZ=ON and clang.
foreach(target fuzz_packing_csv fuzz_case_toml)
    add_executable(${target} ${target}.cpp)
    target_link_libraries(${target} PRIVATE dempnm_lab)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    dempnm_set_warnings(${target})
endforeach()
