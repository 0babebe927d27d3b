# datasets: motor babbling (simulated cell, imported real logs) and scene layouts.
bodyspace_folder_library(datasets DEPS bodyspace_hw bodyspace_io)
