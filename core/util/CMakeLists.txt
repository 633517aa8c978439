gd_part(util SOURCES problem.cpp csv.cpp fs.cpp hash.cpp format.cpp json_file.cpp json_parse.cpp stats.cpp huge_pages.cpp)
