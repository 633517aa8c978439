target_sources(gazedrop_core PRIVATE segments.cpp label_store.cpp journal.cpp drive_lock.cpp)
