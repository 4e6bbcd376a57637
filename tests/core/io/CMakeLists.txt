unfold_add_test(unfold_io_test read_scene_test.cpp write_scene_test.cpp malformed_input_test.cpp draco_write_test.cpp test_gltf.cpp)
target_link_libraries(unfold_io_test PRIVATE nlohmann_json::nlohmann_json unfold_draco)
target_compile_definitions(unfold_io_test PRIVATE UNFOLD_FUZZ_REGRESSIONS="${PROJECT_SOURCE_DIR}/tests/fuzz/regressions")
