gd_part(infer SOURCES predictor.cpp result_cache.cpp drive_predictions.cpp estimate_drive.cpp USES input nn drive gaze)
