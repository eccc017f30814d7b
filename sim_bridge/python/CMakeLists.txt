# burrow_sim_py: sim_bridge's BatchEnv for Python (pybind11, numpy arrays in and out), loaded by
# Debian's python3 (BURROW_PYTHON). Built into build/python/, so
#   PYTHONPATH=build/python /usr/bin/python3 -c "import burrow_sim_py"
# works from the build tree. Not installed: training runs from a build tree (tools/train).
pybind11_add_module(burrow_sim_py batch_env_module.cc)
burrow_target_defaults(burrow_sim_py)
# burrow_policy: the bundle loader and DepthPreprocessor the controller runs (DepthPreprocessor class).
target_link_libraries(burrow_sim_py PRIVATE burrow_sim burrow_policy)
set_target_properties(burrow_sim_py PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
