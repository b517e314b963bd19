# bench_tonemap_ops: the in-memory half of tools/bench_tonemap.sh (a benchmark, not a test).
add_executable(bench_tonemap_ops bench_tonemap_ops.cpp)
target_link_libraries(bench_tonemap_ops PRIVATE darkroom_tonemap CLI11::CLI11 fmt::fmt darkroom_warnings)

# chart_local: the speed/accuracy chart of the local operators (tools/chart_local.sh).
add_executable(chart_local chart_local.cpp)
target_link_libraries(chart_local PRIVATE darkroom_tonemap CLI11::CLI11 fmt::fmt darkroom_warnings)
# bench_noise_gain: every operator's noise gain (tools/bench_local.sh).
add_executable(bench_noise_gain bench_noise_gain.cpp)
target_link_libraries(bench_noise_gain PRIVATE darkroom_tonemap CLI11::CLI11 fmt::fmt darkroom_warnings)
# bench_noise_bands: noise amplification per luminance band, every operator.
add_executable(bench_noise_bands bench_noise_bands.cpp)
target_link_libraries(bench_noise_bands PRIVATE darkroom_tonemap CLI11::CLI11 fmt::fmt darkroom_warnings)
# bench_rmse: a render's RMSE against a reference, for tools/bench_sampler.sh.
add_executable(bench_rmse bench_rmse.cpp)
target_link_libraries(bench_rmse PRIVATE darkroom_merge CLI11::CLI11 fmt::fmt darkroom_warnings)
# denoise_quality: relMSE and SSIM against a two-seed reference, and the variance check, for
# tools/chart_denoise.sh and tools/denoise_variance.sh.
if(DARKROOM_BUILD_RENDERER)
  add_executable(denoise_quality denoise_quality.cpp)
  target_link_libraries(denoise_quality PRIVATE darkroom_merge darkroom_tonemap CLI11::CLI11 fmt::fmt darkroom_warnings)
endif()
# dark_noise: the noise of 8-bit outputs over the darkest pixels of their input (tools/dark_noise.sh).
add_executable(dark_noise dark_noise.cpp)
target_link_libraries(dark_noise PRIVATE darkroom_tonemap CLI11::CLI11 fmt::fmt darkroom_warnings)
