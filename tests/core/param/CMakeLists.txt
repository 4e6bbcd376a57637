unfold_add_test(unfold_param_test lscm_test.cpp param_test.cpp)
unfold_add_test(unfold_arap_test arap_test.cpp)
unfold_add_test(unfold_slim_test slim_test.cpp)
unfold_add_test(unfold_abf_test abf_test.cpp)
unfold_add_test(unfold_param_family_test tutte_test.cpp floater_test.cpp harmonic_test.cpp scp_test.cpp
                family_corpus_test.cpp conformal_refinement_test.cpp)
unfold_add_test(unfold_bff_test bff_test.cpp)
unfold_add_test(unfold_cetm_test cetm_test.cpp)
unfold_add_test(unfold_circle_patterns_test circle_patterns_test.cpp)
