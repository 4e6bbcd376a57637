# unfold::core — the library. One target per folder; unfold::core links them all.
add_subdirectory(common)
add_subdirectory(mesh)
add_subdirectory(io)
add_subdirectory(segment)
add_subdirectory(param)
add_subdirectory(pack)
add_subdirectory(metrics)
add_subdirectory(pipeline)
add_subdirectory(preview)

add_library(unfold_core INTERFACE)
add_library(unfold::core ALIAS unfold_core)
target_link_libraries(unfold_core INTERFACE
  unfold::common unfold::mesh unfold::io unfold::segment unfold::param unfold::pack unfold::metrics
  unfold::pipeline unfold::preview)
