gd_part(drive SOURCES drive.cpp drive_hash.cpp drive_reader.cpp drive_writer.cpp frame_cache.cpp video_index.cpp video_frames.cpp dataset.cpp drive_lock.cpp image_header.cpp
        USES util)
