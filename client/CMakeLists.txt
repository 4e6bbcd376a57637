# The `unfold` client: a library (tested) plus a thin executable.
add_library(unfold_client_lib STATIC cli_options.cpp files.cpp progress.cpp retry.cpp batch.cpp local_command.cpp
  event_stream.cpp submit_command.cpp)
add_library(unfold::client ALIAS unfold_client_lib)
target_include_directories(unfold_client_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(unfold_client_lib PUBLIC unfold::core unfold::pool nlohmann_json::nlohmann_json PRIVATE unfold_warnings
  PkgConfig::HTTPLIB)

add_executable(unfold main.cpp)
target_link_libraries(unfold PRIVATE unfold::client unfold_warnings)
