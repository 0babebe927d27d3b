# perception: RGB-D frames / point clouds of the tray -> detected scene.
bodyspace_folder_library(perception DEPS bodyspace_hw bodyspace_io bodyspace_pcl ${OpenCV_LIBS})
