add_library(unfold_segment STATIC segment.cpp components.cpp coplanar_charts.cpp flat_charts.cpp halve_chart.cpp cut_graph.cpp wedges.cpp small_charts.cpp smooth_boundaries.cpp split_chart.cpp chart.cpp patch.cpp)
add_library(unfold::segment ALIAS unfold_segment)
target_link_libraries(unfold_segment PUBLIC unfold::common unfold::mesh PRIVATE unfold::pack unfold_warnings)
