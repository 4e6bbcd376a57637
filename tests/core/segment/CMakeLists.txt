unfold_add_test(unfold_segment_test segment_test.cpp split_chart_test.cpp chart_test.cpp components_test.cpp
                smooth_boundaries_test.cpp)
