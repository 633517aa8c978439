target_sources(gazedrop_core PRIVATE gaze_map.cpp)
