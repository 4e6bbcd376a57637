# unfold::proto — the API contract (OpenAPI + JSON Schemas), compiled into the binaries that serve and test it.
# configure_file re-runs when a document changes, so the embedded copy never goes stale.
set(UNFOLD_PROTO_DOCS openapi.json schemas/options.schema.json schemas/job_status.schema.json
    schemas/metrics.schema.json schemas/error.schema.json schemas/job_list.schema.json)
set(UNFOLD_PROTO_ENTRIES "")
foreach(doc IN LISTS UNFOLD_PROTO_DOCS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${doc})
    file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${doc} content)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${doc})
    string(APPEND UNFOLD_PROTO_ENTRIES "    {\"${doc}\", R\"UNFOLD_PROTO(${content})UNFOLD_PROTO\"},\n")
  endif()
endforeach()
configure_file(proto_documents.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/proto_documents.cpp @ONLY)

add_library(unfold_proto STATIC ${CMAKE_CURRENT_BINARY_DIR}/proto_documents.cpp)
add_library(unfold::proto ALIAS unfold_proto)
target_include_directories(unfold_proto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
