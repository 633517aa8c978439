target_sources(gazedrop_core PRIVATE problem.cpp csv.cpp fs.cpp hash.cpp format.cpp json_file.cpp json_parse.cpp stats.cpp)
