# The estimated maps of a drive come from the gaze network (nn), which no gaze header exposes.
gd_part(gaze SOURCES gaze_map.cpp gaze_map_dense.cpp saliency_metrics.cpp saliency_io.cpp estimated_gaze.cpp
                     frame_gaze_stats.cpp gaze_eval.cpp gaze_cache.cpp fixation_detector.cpp
        USES drive USES_PRIVATE nn)
