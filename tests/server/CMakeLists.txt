# Server tests: unit tests of each server file, routes over HTTP with a fake job runner (in-process), and
# the real unfold-server binary on the corpus. The schema validator is a library of its own.
find_package(OpenSSL REQUIRED)  # the callback test recomputes HMAC signatures
add_library(unfold_json_schema STATIC ${CMAKE_CURRENT_SOURCE_DIR}/../support/json_schema.cpp)
target_include_directories(unfold_json_schema PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(unfold_json_schema PUBLIC unfold::proto nlohmann_json::nlohmann_json PRIVATE unfold_warnings)

unfold_add_test(unfold_server_test
  json_schema_test.cpp
  config_test.cpp
  error_mapping_test.cpp
  job_queue_test.cpp
  job_store_test.cpp
  routes_test.cpp
  server_binary_test.cpp
  operations_test.cpp
  durability_binary_test.cpp
  stream_routes_test.cpp
  stream_parts_test.cpp
  stream_binary_test.cpp)
target_link_libraries(unfold_server_test PRIVATE unfold::server unfold_json_schema PkgConfig::HTTPLIB OpenSSL::Crypto)
target_include_directories(unfold_server_test SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(unfold_server_test PRIVATE ${STB_LIBRARY})
target_compile_definitions(unfold_server_test PRIVATE UNFOLD_SERVER_BINARY="$<TARGET_FILE:unfold-server>")
add_dependencies(unfold_server_test unfold-server)

# --redis: a redis-server of its own (skipped when redis-server is not installed) and two real replicas.
unfold_add_test(unfold_redis_test redis_test.cpp)
target_link_libraries(unfold_redis_test PRIVATE unfold::server PkgConfig::HTTPLIB)
target_compile_definitions(unfold_redis_test PRIVATE UNFOLD_SERVER_BINARY="$<TARGET_FILE:unfold-server>")
add_dependencies(unfold_redis_test unfold-server)
# The load test: the real binary under 64 concurrent clients for 60 s. Its own executable, labelled `load`
# (ctest -LE load skips it, -L load runs it alone); it runs serially, so that it neither slows nor is slowed by
# other tests; UNFOLD_LOAD_SECONDS shortens it.
add_executable(unfold_server_load_test load_test.cpp)
target_link_libraries(unfold_server_load_test PRIVATE unfold_test_support unfold_warnings PkgConfig::HTTPLIB
  nlohmann_json::nlohmann_json)
target_compile_definitions(unfold_server_load_test PRIVATE UNFOLD_SERVER_BINARY="$<TARGET_FILE:unfold-server>")
add_dependencies(unfold_server_load_test unfold-server)
gtest_discover_tests(unfold_server_load_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS load TIMEOUT 300 RUN_SERIAL TRUE)
