unfold_add_test(unfold_preview_test uv_preview_test.cpp)
target_include_directories(unfold_preview_test SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(unfold_preview_test PRIVATE ${STB_LIBRARY})
