# nn: the CNN engine (tensors, layers, modulated dropout, PilotNet, the gaze network, Adam, the model file).
gd_part(nn SOURCES
  tensor.cpp parameters.cpp thread_pool.cpp
  conv2d.cpp dense.cpp activations.cpp modulated_dropout.cpp loss.cpp adam.cpp init.cpp
  pilotnet.cpp model_file.cpp model_reader.cpp driving_model.cpp input_spec.cpp
  conv2d_direct.cpp slot_reduction.cpp
  pad2d.cpp conv_transpose2d.cpp instance_norm.cpp gaze_activations.cpp concat.cpp dropout.cpp gaze_loss.cpp
  gaze_net.cpp gaze_model.cpp
  kernels/gemm_eigen.cpp kernels/conv2d_gemm.cpp
  kernels/conv_direct.cpp kernels/conv_direct_avx512.cpp kernels/conv_transposed_direct.cpp
  USES util)

# Adam's update takes a square root per parameter; with errno semantics GCC keeps the loop scalar
# (sqrt of a negative sets errno), and its argument is never negative.
set_source_files_properties(adam.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno SKIP_PRECOMPILE_HEADERS ON)

if(GAZEDROP_SANITIZE)
  # The sanitizer build compiles at -O1 to halve its compile time (docs/testing.md). The compute
  # kernels get -O2 all the same, instrumented like the rest: Eigen's GEMM relies on inlining that
  # -O1 does not do, and without it the trainings of the suite run many times slower still. They
  # skip the precompiled header, which is built at -O1: GCC 12 crashes (an internal compiler error
  # in conv2d.cpp) when a file's -O level differs from its precompiled header's.
  set_source_files_properties(kernels/gemm_eigen.cpp kernels/conv2d_gemm.cpp kernels/conv_direct.cpp
                              kernels/conv_direct_avx512.cpp kernels/conv_transposed_direct.cpp conv2d.cpp dense.cpp
                              conv_transpose2d.cpp
                              PROPERTIES COMPILE_OPTIONS -O2 SKIP_PRECOMPILE_HEADERS ON)
endif()
if(GAZEDROP_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 warns falsely inside its own avx512fintrin.h (`__Y` used uninitialized: the
  # _mm512_undefined_ps idiom) once Eigen's AVX-512 kernels are inlined at -O2 under ASan.
  set_property(SOURCE kernels/gemm_eigen.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-uninitialized)
endif()
