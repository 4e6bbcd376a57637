add_library(unfold_param STATIC param.cpp lscm.cpp sparse_solver.cpp)
add_library(unfold::param ALIAS unfold_param)
target_link_libraries(unfold_param PUBLIC unfold::common unfold::mesh PRIVATE unfold_warnings unfold_cholmod)
