gd_part(train SOURCES training_set.cpp trainer.cpp gaze_trainer.cpp collective.cpp shards.cpp USES input)
