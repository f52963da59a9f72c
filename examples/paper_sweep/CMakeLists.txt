# The paper sweep's fit helper: sweep.py (beside this file) calls it for every fit in its figures,
# so that the figures use the library's tested fits (include/rheodem/analysis/fit.hpp,
# cluster_length.hpp, scaling_model.hpp). sweep.py looks for it in build/examples/paper_sweep/.
add_executable(paper_sweep_fit fit_tool.cpp)
target_link_libraries(paper_sweep_fit PRIVATE rheodem::rheodem rheodem_build_flags nlohmann_json::nlohmann_json)
