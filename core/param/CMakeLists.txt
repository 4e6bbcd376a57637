add_library(unfold_param STATIC param.cpp lscm.cpp sparse_solver.cpp cholmod_factor.cpp)
add_library(unfold::param ALIAS unfold_param)
# unfold_suitesparse: CHOLMOD, and UMFPACK for the sparse LU of the non-symmetric fixed-boundary systems
# (floater's mean-value weights). It brings OpenMP too: CHOLMOD opens OpenMP regions inside large
# factorizations, and sparse_solver.cpp and slim.cpp keep them on the job's thread (omp_set_num_threads).
target_link_libraries(unfold_param PUBLIC unfold::common unfold::mesh PRIVATE unfold_warnings unfold_suitesparse)
target_sources(unfold_param PRIVATE arap.cpp hybrid.cpp target_fit.cpp slim.cpp local_frames.cpp)
target_sources(unfold_param PRIVATE abf.cpp angle_layout.cpp block_matrix.cpp)
target_sources(unfold_param PRIVATE chart_util.cpp fixed_boundary.cpp tutte.cpp floater.cpp harmonic.cpp scp.cpp)
target_sources(unfold_param PRIVATE bff.cpp bff_curve.cpp planar_projection.cpp)
target_sources(unfold_param PRIVATE clausen.cpp layout_from_lengths.cpp cetm.cpp circle_patterns.cpp intrinsic_delaunay.cpp)

# BLAS and LAPACK for the SuiteSparse archives, opened on first use (see lazy_blas.cpp and the root
# CMakeLists.txt's unfold_suitesparse).
add_library(unfold_lazy_blas STATIC lazy_blas.cpp)
target_include_directories(unfold_lazy_blas PRIVATE ${PROJECT_SOURCE_DIR}/core)
target_link_libraries(unfold_lazy_blas PRIVATE ${CMAKE_DL_LIBS} unfold_warnings)
