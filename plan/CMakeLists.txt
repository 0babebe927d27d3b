# plan: PMP reaching, target selection, collision anticipation, cooperation, programs.
bodyspace_folder_library(plan DEPS bodyspace_learn bodyspace_perception bodyspace_datasets
                         bodyspace_hw bodyspace_io)
