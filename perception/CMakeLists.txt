# perception: RGB-D frames / point clouds of the tray -> detected scene.
# PCL's RANSAC, clustering and ICP run in pcl_baseline.cc at baseline x86-64 behind a POD
# interface (pcl_baseline.h; CMakeLists.txt: the ISA firewall).
bodyspace_folder_library(perception DEPS bodyspace_hw bodyspace_io ${OpenCV_LIBS}
                         BASELINE_DEPS bodyspace_pcl)
