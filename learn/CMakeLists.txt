# learn: body model (MLP + Levenberg-Marquardt) and space model (growing neural gas + fields).
bodyspace_folder_library(learn DEPS bodyspace_io bodyspace_cholmod OpenMP::OpenMP_CXX
                         ${OpenCV_LIBS})
