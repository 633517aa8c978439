gd_part(labels SOURCES segments.cpp label_store.cpp journal.cpp drive_summary.cpp USES drive)
