# The highway simulator (docs/simulator.md).
gd_part(sim SOURCES
  rng.cpp road.cpp tracks.cpp track.cpp scenery.cpp camera.cpp vehicle.cpp traffic.cpp
  painter.cpp renderer.cpp render_objects.cpp scenario.cpp expert.cpp gaze_model.cpp sim_drive.cpp closed_loop.cpp
  USES drive)
