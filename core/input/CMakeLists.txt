# A frame prepared for the network (decode, crop, resize, the gaze map through the same crop, batches),
# shared by training and prediction.
gd_part(input SOURCES gaze_provider.cpp frame_set.cpp augment.cpp batch_builder.cpp USES nn drive labels gaze)
