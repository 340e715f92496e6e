find_package(GTest REQUIRED)
find_package(mujoco REQUIRED)
include(GoogleTest)

# One executable per module, mirroring src/.
function(lookat_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

lookat_test(test_geometry SOURCES geometry/rotation_test.cpp LIBS lookat_geometry)
lookat_test(test_robot SOURCES robot/kinematics_test.cpp robot/mjcf_test.cpp
            LIBS lookat_robot mujoco::mujoco)
lookat_test(test_ik SOURCES ik/ik_solver_test.cpp LIBS lookat_ik)
lookat_test(test_spaces SOURCES spaces/spaces_test.cpp LIBS lookat_spaces)
lookat_test(test_sim SOURCES sim/world_test.cpp sim/visibility_test.cpp LIBS lookat_sim lookat_ik)
lookat_test(test_expert SOURCES expert/expert_test.cpp LIBS lookat_expert)
lookat_test(test_data SOURCES data/dataset_test.cpp data/normalizer_test.cpp LIBS lookat_data lookat_expert ${HDF5_C_LIBRARIES})
target_include_directories(test_data PRIVATE ${HDF5_C_INCLUDE_DIRS})  # to write a format-1 file as old lookat did
lookat_test(test_observation SOURCES observation/observation_test.cpp LIBS lookat_observation lookat_sim)
lookat_test(test_policy SOURCES policy/policy_test.cpp policy/data_parallel_test.cpp
            LIBS lookat_policy lookat_data ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json)
target_include_directories(test_policy PRIVATE ${CMAKE_SOURCE_DIR}/src)
add_dependencies(test_policy lookat)  # the data-parallel tests start ranks of the real binary
target_compile_definitions(test_policy PRIVATE LOOKAT_BIN="$<TARGET_FILE:lookat>")
lookat_test(test_eval SOURCES eval/evaluate_test.cpp LIBS lookat_eval lookat_expert lookat_policy)
lookat_test(test_analysis SOURCES analysis/analysis_test.cpp analysis/target_view_test.cpp
            LIBS lookat_analysis lookat_data lookat_expert)
lookat_test(test_teleop SOURCES teleop/teleop_test.cpp LIBS lookat_teleop lookat_data)
lookat_test(test_study SOURCES study/config_test.cpp study/stage_lock_test.cpp LIBS lookat_study lookat_policy_config)
lookat_test(test_cli SOURCES cli/cli_test.cpp LIBS lookat_cli_lib stb)
add_dependencies(test_cli lookat)
# The CLI tests drive the real binary.
target_compile_definitions(test_cli PRIVATE LOOKAT_BIN="$<TARGET_FILE:lookat>")

# The GPU check's own path, run on the CPU (on a CUDA machine: scripts/gpu-check.sh).
add_test(NAME Policy.GpuCheckPassesOnTheCpu
         COMMAND $<TARGET_FILE:lookat-gpu-check> --preset tiny --obs image --image 32 --batch 8 --allow-cpu)
set_tests_properties(Policy.GpuCheckPassesOnTheCpu PROPERTIES PASS_REGULAR_EXPRESSION "\"passed\":true")

# lookat convert's zarr store as Python's zarr (and so diffusion_policy) reads
# it, and the store converted back to the same bytes.
add_test(NAME Data.ZarrStoreReadsInPythonAndConvertsBackExactly
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/data/zarr_round_trip.py $<TARGET_FILE:lookat>)
set_tests_properties(Data.ZarrStoreReadsInPythonAndConvertsBackExactly PROPERTIES
                     PASS_REGULAR_EXPRESSION "converts back to the same dataset")

# The dataset as h5py (and so robomimic) users read it.
add_test(NAME Data.H5pyReadsTheDataset
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/data/h5py_reads_dataset.py $<TARGET_FILE:lookat>)

# The keyboard device through real X key events on a virtual display.
add_test(NAME Teleop.TheKeyboardDrivesTheGripperThroughTheWindow
         COMMAND xvfb-run -a -s "-screen 0 1400x900x24" ${CMAKE_CURRENT_SOURCE_DIR}/teleop/keyboard_under_xvfb.sh
                 $<TARGET_FILE:lookat>)
set_tests_properties(Teleop.TheKeyboardDrivesTheGripperThroughTheWindow PROPERTIES
                     PASS_REGULAR_EXPRESSION "the keyboard drove the gripper along" TIMEOUT 120)
