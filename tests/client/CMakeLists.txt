unfold_add_test(unfold_client_test cli_options_test.cpp event_stream_test.cpp uvjudge_agreement_test.cpp submit_test.cpp batch_test.cpp
  submit_retry_test.cpp)
target_link_libraries(unfold_client_test PRIVATE unfold::submit PkgConfig::HTTPLIB)
target_compile_definitions(unfold_client_test PRIVATE UNFOLD_CLI="$<TARGET_FILE:unfold>"
  UNFOLD_SERVER="$<TARGET_FILE:unfold-server>")
add_dependencies(unfold_client_test unfold unfold-server)
