gd_part(import SOURCES
  import_report.cpp
  clock.cpp
  text_table.cpp
  table_reader.cpp
  data_rows.cpp
  gaze_import.cpp
  udacity.cpp
  pupil.cpp
  pupil_events.cpp
  tobii_csv.cpp
  tobii_fixations.cpp
  tobii_tsv.cpp
  dreyeve.cpp
  datad.cpp
  datad_drive.cpp
  dreyeve_drive.cpp
  video_import.cpp
  gaze_align.cpp
  USES drive labels)
