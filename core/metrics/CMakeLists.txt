add_library(unfold_metrics STATIC measure.cpp combine.cpp page_raster.cpp chart_gate.cpp metrics_json.cpp uv_triangle.cpp
  overlap_search.cpp boundary_certificate.cpp)
add_library(unfold::metrics ALIAS unfold_metrics)
target_link_libraries(unfold_metrics PUBLIC unfold::common unfold::mesh nlohmann_json::nlohmann_json
  PRIVATE unfold_warnings)
