# hw: robots, gripper, camera and cell; true kinematics and the simulator. Never includes learn/.
bodyspace_folder_library(hw DEPS bodyspace_io urdfdom::urdfdom_model embree ${OpenCV_LIBS}
                         bodyspace_pcl)
