add_library(unfold_pipeline STATIC job_options.cpp atlas_builder.cpp atlas_packer.cpp split_long_chart.cpp halve_planar_charts.cpp merge_charts.cpp report.cpp pipeline.cpp)
add_library(unfold::pipeline ALIAS unfold_pipeline)
target_link_libraries(unfold_pipeline
  PUBLIC unfold::common unfold::io unfold::segment unfold::param unfold::pack unfold::metrics
         nlohmann_json::nlohmann_json
  PRIVATE unfold_warnings)
