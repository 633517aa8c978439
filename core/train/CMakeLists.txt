target_sources(gazedrop_core PRIVATE input_spec.cpp gaze_variant.cpp frame_set.cpp augment.cpp)
