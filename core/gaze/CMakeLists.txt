target_sources(gazedrop_core PRIVATE gaze_map.cpp gaze_map_dense.cpp saliency_metrics.cpp saliency_io.cpp estimated_gaze.cpp
                                     frame_gaze_stats.cpp gaze_eval.cpp gaze_cache.cpp estimate_drive.cpp)
