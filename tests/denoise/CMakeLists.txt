# denoise: the filters against their references and the pipeline's properties on synthetic
# renders (unit), the program end to end (cli), and rendered scenes (slow: about 90 s).
darkroom_add_gtest(denoise_test LABELS unit
  SOURCES filters_test.cpp input_test.cpp pipeline_test.cpp tonemap_noise_test.cpp
  LIBS darkroom_denoise darkroom_tonemap TBB::tbb)
darkroom_add_gtest(denoise_cli_test LABELS cli SOURCES denoise_cli_test.cpp LIBS darkroom_denoise)
add_dependencies(denoise_cli_test denoise exrmerge)
darkroom_add_gtest(denoise_rendered_test LABELS slow SOURCES rendered_test.cpp LIBS darkroom_common)
add_dependencies(denoise_rendered_test render exrmerge denoise)
