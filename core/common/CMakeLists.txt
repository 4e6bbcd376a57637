add_library(unfold_common STATIC result.cpp heap_tuning.cpp)
add_library(unfold::common ALIAS unfold_common)
target_include_directories(unfold_common PUBLIC ${PROJECT_SOURCE_DIR}/core)
target_link_libraries(unfold_common PRIVATE unfold_warnings)
