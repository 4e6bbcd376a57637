# The `unfold` client: libraries (tested) plus thin executables. `unfold submit` hands over to unfold-submit,
# built and installed beside it, so that `unfold local` does not load the HTTP client: Debian's cpp-httplib
# brings OpenSSL, brotli and zlib, 7 ms of the 70 ms a 5k-triangle mesh takes.
add_library(unfold_client_lib STATIC cli_options.cpp files.cpp progress.cpp retry.cpp batch.cpp local_command.cpp)
add_library(unfold::client ALIAS unfold_client_lib)
target_include_directories(unfold_client_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(unfold_client_lib PUBLIC unfold::core unfold::pool nlohmann_json::nlohmann_json PRIVATE unfold_warnings)

add_library(unfold_submit_lib STATIC event_stream.cpp submit_command.cpp)
add_library(unfold::submit ALIAS unfold_submit_lib)
target_link_libraries(unfold_submit_lib PUBLIC unfold::client PRIVATE unfold_warnings PkgConfig::HTTPLIB)

add_executable(unfold-submit submit_main.cpp)
target_link_libraries(unfold-submit PRIVATE unfold::submit unfold_warnings)

add_executable(unfold main.cpp)
target_link_libraries(unfold PRIVATE unfold::client unfold_warnings)
# A static libstdc++ spares each `unfold local` the loading and symbol lookups of the shared one: its start
# (`unfold --help`) took 5.6 ms, 3.7 ms this way. Nothing it loads brings libstdc++ back (core/io/tinygltf.cpp).
target_link_options(unfold PRIVATE -static-libstdc++ -static-libgcc)
add_dependencies(unfold unfold-submit)  # `unfold submit` needs it
