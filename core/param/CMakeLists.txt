add_library(unfold_param STATIC param.cpp lscm.cpp sparse_solver.cpp)
add_library(unfold::param ALIAS unfold_param)
target_link_libraries(unfold_param PUBLIC unfold::common unfold::mesh PRIVATE unfold_warnings unfold_cholmod)
# CHOLMOD opens OpenMP regions inside large factorizations; sparse_solver.cpp keeps them on the job's thread.
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(unfold_param PRIVATE OpenMP::OpenMP_CXX)
target_sources(unfold_param PRIVATE arap.cpp slim.cpp local_frames.cpp)
