unfold_add_test(unfold_pipeline_test job_options_test.cpp pipeline_test.cpp job_options_fuzz_regression_test.cpp
                fallback_test.cpp whole_components_test.cpp many_components_test.cpp shared_atlas_test.cpp
                parallel_unfold_test.cpp split_long_chart_test.cpp input_seams_test.cpp merge_charts_test.cpp
                planar_charts_test.cpp)
target_link_libraries(unfold_pipeline_test PRIVATE unfold::pool)
