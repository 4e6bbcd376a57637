# unfold::preview — the UV layout of a result drawn as a picture, and its PNG encoding.
add_library(unfold_preview STATIC uv_layout.cpp uv_preview.cpp png_encode.cpp)
add_library(unfold::preview ALIAS unfold_preview)
target_include_directories(unfold_preview SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(unfold_preview PUBLIC unfold::common unfold::mesh unfold::io Eigen3::Eigen
  PRIVATE unfold_warnings nlohmann_json::nlohmann_json)
