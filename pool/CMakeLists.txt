# unfold::pool — threads behind core's Executor interface, for the server and the CLI (core links none).
add_library(unfold_pool STATIC thread_pool.cpp)
add_library(unfold::pool ALIAS unfold_pool)
target_include_directories(unfold_pool PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(unfold_pool PUBLIC unfold::common Threads::Threads PRIVATE unfold_warnings)
