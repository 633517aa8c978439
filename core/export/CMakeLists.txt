gd_part(export SOURCES export_style.cpp overlay.cpp gaze_trail.cpp timeline_plot.cpp export_tables.cpp export_job.cpp chart.cpp USES drive gaze labels infer)
