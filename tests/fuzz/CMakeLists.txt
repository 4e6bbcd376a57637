# libFuzzer targets (clang only; configured by scripts/fuzz.sh with -DUNFOLD_FUZZ=ON). The libraries are built
# with -fsanitize=fuzzer-no-link,address,undefined through CMAKE_CXX_FLAGS; each target links the fuzzer main.
foreach(target read_scene draco job_options pipeline)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE unfold::core nlohmann_json::nlohmann_json unfold_warnings)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
