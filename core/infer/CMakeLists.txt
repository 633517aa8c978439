target_sources(gazedrop_core PRIVATE predictor.cpp result_cache.cpp drive_predictions.cpp)
