target_sources(gazedrop_core PRIVATE drive.cpp drive_reader.cpp drive_writer.cpp frame_cache.cpp dataset.cpp drive_summary.cpp)
