# Microbenchmarks (Google Benchmark). Speed targets are checked here, never in unit tests.
function(rheodem_add_bench src)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rheodem::rheodem rheodem_build_flags benchmark::benchmark)
endfunction()
rheodem_add_bench(contact/bench_contact.cpp)
rheodem_add_bench(step/bench_step.cpp)
rheodem_add_bench(kernels/bench_kernels.cpp)

# bench/vs_liggghts/vs_liggghts (script) builds and runs this program
add_executable(vs_liggghts_run vs_liggghts/vs_liggghts.cpp)
target_link_libraries(vs_liggghts_run PRIVATE rheodem::rheodem rheodem_build_flags)
