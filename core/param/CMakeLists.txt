add_library(unfold_param STATIC param.cpp lscm.cpp sparse_solver.cpp)
add_library(unfold::param ALIAS unfold_param)
target_link_libraries(unfold_param PUBLIC unfold::common unfold::mesh PRIVATE unfold_warnings unfold_cholmod)
# CHOLMOD opens OpenMP regions inside large factorizations; sparse_solver.cpp keeps them on the job's thread.
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(unfold_param PRIVATE OpenMP::OpenMP_CXX)
target_sources(unfold_param PRIVATE arap.cpp hybrid.cpp target_fit.cpp slim.cpp local_frames.cpp)
target_sources(unfold_param PRIVATE abf.cpp angle_layout.cpp block_matrix.cpp)
target_sources(unfold_param PRIVATE chart_util.cpp fixed_boundary.cpp tutte.cpp floater.cpp harmonic.cpp scp.cpp)
# UMFPACK: the sparse LU of the non-symmetric fixed-boundary systems (floater's mean-value weights).
find_library(UMFPACK_LIBRARY NAMES umfpack REQUIRED)
target_link_libraries(unfold_param PRIVATE ${UMFPACK_LIBRARY})
target_sources(unfold_param PRIVATE bff.cpp bff_curve.cpp planar_projection.cpp)
target_sources(unfold_param PRIVATE clausen.cpp layout_from_lengths.cpp cetm.cpp circle_patterns.cpp intrinsic_delaunay.cpp)
