# nn: the CNN engine (tensors, layers, modulated dropout, PilotNet, the gaze network, Adam, the model file).
gd_part(nn SOURCES
  tensor.cpp parameters.cpp thread_pool.cpp
  conv2d.cpp dense.cpp activations.cpp modulated_dropout.cpp loss.cpp adam.cpp init.cpp
  pilotnet.cpp model_file.cpp model_reader.cpp driving_model.cpp input_spec.cpp
  conv2d_direct.cpp
  pad2d.cpp conv_transpose2d.cpp instance_norm.cpp gaze_activations.cpp concat.cpp dropout.cpp gaze_loss.cpp
  gaze_net.cpp gaze_model.cpp
  kernels/gemm_eigen.cpp kernels/conv2d_gemm.cpp
  kernels/conv_direct.cpp kernels/conv_direct_avx512.cpp
  USES util)
