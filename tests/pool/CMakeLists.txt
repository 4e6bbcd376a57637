unfold_add_test(unfold_pool_test thread_pool_test.cpp)
target_link_libraries(unfold_pool_test PRIVATE unfold::pool)
