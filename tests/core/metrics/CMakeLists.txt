unfold_add_test(unfold_metrics_test measure_test.cpp chart_gate_test.cpp uvjudge_agreement_test.cpp
  glb_agreement_test.cpp metrics_schema_test.cpp boundary_certificate_test.cpp)
target_link_libraries(unfold_metrics_test PRIVATE unfold::proto unfold::pool)
