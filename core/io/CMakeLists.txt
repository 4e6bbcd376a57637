add_library(unfold_io STATIC
  accessor.cpp
  draco_decode.cpp
  draco_encode.cpp
  glb.cpp
  read_drc.cpp
  read_gltf.cpp
  read_scene.cpp
  tinygltf.cpp
  triangulate.cpp
  vertex_attributes.cpp
  write_scene.cpp)
add_library(unfold::io ALIAS unfold_io)
target_link_libraries(unfold_io
  PUBLIC unfold::common unfold::mesh Eigen3::Eigen
  PRIVATE unfold_warnings unfold_draco nlohmann_json::nlohmann_json)
