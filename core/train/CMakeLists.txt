target_sources(gazedrop_core PRIVATE gaze_provider.cpp frame_set.cpp augment.cpp)
