# learn: body model (MLP + Levenberg-Marquardt) and space model (growing neural gas + fields).
bodyspace_folder_library(learn DEPS bodyspace_io bodyspace_cholmod OpenMP::OpenMP_CXX
                         ${OpenCV_LIBS})
# OpenBLAS's header path and BODYSPACE_HAVE_OPENBLAS stay inside learn/ (only learn/blas.cc
# reads them); the library itself is linked into everything that links learn.
target_link_libraries(bodyspace_learn PRIVATE bodyspace_blas)
