unfold_add_test(unfold_param_test lscm_test.cpp param_test.cpp)
