target_sources(gazedrop_core PRIVATE gaze_provider.cpp frame_set.cpp augment.cpp batch_builder.cpp training_set.cpp trainer.cpp gaze_trainer.cpp)
