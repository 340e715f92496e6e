find_package(GTest REQUIRED)
find_package(mujoco REQUIRED)
include(GoogleTest)

# Every test has a time limit (seconds): a hung test fails by name instead of
# holding CI. Tests.EveryTestHasATimeLimit (below) checks that none lacks one.
set(LOOKAT_TEST_TIMEOUT 300)

# One executable per module, mirroring src/; TIMEOUT overrides the limit of each of its tests.
function(lookat_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT ${LOOKAT_TEST_TIMEOUT})
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${T_TIMEOUT})
endfunction()

# A test that runs a command; PASS names the line its output must hold.
function(lookat_command_test name)
  cmake_parse_arguments(T "" "TIMEOUT;PASS" "COMMAND" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT ${LOOKAT_TEST_TIMEOUT})
  endif()
  add_test(NAME ${name} COMMAND ${T_COMMAND})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT})
  if(T_PASS)
    set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${T_PASS}")
  endif()
endfunction()

lookat_test(test_geometry SOURCES geometry/rotation_test.cpp LIBS lookat_geometry)
lookat_test(test_robot SOURCES robot/kinematics_test.cpp robot/mjcf_test.cpp
            LIBS lookat_robot mujoco::mujoco)
lookat_test(test_ik SOURCES ik/ik_solver_test.cpp LIBS lookat_ik)
lookat_test(test_spaces SOURCES spaces/spaces_test.cpp LIBS lookat_spaces)
lookat_test(test_sim SOURCES sim/world_test.cpp sim/visibility_test.cpp LIBS lookat_sim lookat_ik)
lookat_test(test_expert SOURCES expert/expert_test.cpp LIBS lookat_expert lookat_spaces)
lookat_test(test_data SOURCES data/dataset_test.cpp data/normalizer_test.cpp data/provenance_test.cpp data/rollout_table_test.cpp LIBS lookat_data lookat_expert ${HDF5_C_LIBRARIES})
target_include_directories(test_data PRIVATE ${HDF5_C_INCLUDE_DIRS})  # to write a format-1 file as old lookat did
lookat_test(test_observation SOURCES observation/observation_test.cpp LIBS lookat_observation lookat_sim)
lookat_test(test_policy SOURCES policy/policy_test.cpp policy/mish_test.cpp policy/adamw_test.cpp policy/data_parallel_test.cpp policy/clock_test.cpp
            LIBS lookat_policy lookat_data ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json)
target_include_directories(test_policy PRIVATE ${CMAKE_SOURCE_DIR}/src)
add_dependencies(test_policy lookat)  # the data-parallel tests start ranks of the real binary
target_compile_definitions(test_policy PRIVATE LOOKAT_BIN="$<TARGET_FILE:lookat>" LOOKAT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
lookat_test(test_env SOURCES env/env_test.cpp LIBS lookat_env lookat_expert)
lookat_test(test_eval SOURCES eval/evaluate_test.cpp LIBS lookat_eval lookat_expert lookat_policy)
lookat_test(test_analysis SOURCES analysis/analysis_test.cpp analysis/target_view_test.cpp
            LIBS lookat_analysis lookat_data lookat_expert stb)
lookat_test(test_view SOURCES view/episode_frames_test.cpp LIBS lookat_view lookat_expert)
lookat_test(test_teleop SOURCES teleop/teleop_test.cpp LIBS lookat_teleop lookat_data)
lookat_test(test_study SOURCES study/config_test.cpp study/stage_lock_test.cpp study/runner_parts_test.cpp
            LIBS lookat_study lookat_policy_config)
# The CLI tests drive whole collections, trainings and studies of the real binary.
lookat_test(test_cli SOURCES cli/cli_test.cpp cli/progress_test.cpp LIBS lookat_cli_lib stb TIMEOUT 900)
add_dependencies(test_cli lookat)
# The CLI tests drive the real binary.
target_compile_definitions(test_cli PRIVATE LOOKAT_BIN="$<TARGET_FILE:lookat>")

# The GPU check's own path, run on the CPU (on a CUDA machine: scripts/gpu-check.sh).
lookat_command_test(Policy.GpuCheckPassesOnTheCpu
  COMMAND $<TARGET_FILE:lookat-gpu-check> --preset tiny --obs image --image 32 --batch 8 --allow-cpu
  PASS "\"passed\":true")

# lookat convert's zarr store as Python's zarr (and so diffusion_policy) reads
# it, and the store converted back to the same bytes.
lookat_command_test(Data.ZarrStoreReadsInPythonAndConvertsBackExactly
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/data/zarr_round_trip.py $<TARGET_FILE:lookat>
  PASS "converts back to the same dataset")

# The dataset as h5py (and so robomimic) users read it.
lookat_command_test(Data.H5pyReadsTheDataset
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/data/h5py_reads_dataset.py $<TARGET_FILE:lookat>)

# The keyboard device through real X key events on a virtual display.
lookat_command_test(Teleop.TheKeyboardDrivesTheGripperThroughTheWindow
  COMMAND xvfb-run -a -s "-screen 0 1400x900x24" ${CMAKE_CURRENT_SOURCE_DIR}/teleop/keyboard_under_xvfb.sh
          $<TARGET_FILE:lookat>
  PASS "the keyboard drove the gripper along" TIMEOUT 120)

# The study's web page, opened from file:// in headless Chromium (DevTools protocol).
lookat_command_test(Pages.TheStudysPageOpensInChromium
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pages/report_page_in_chromium.py $<TARGET_FILE:lookat>
          ${CMAKE_SOURCE_DIR}
  PASS "the study's page opens in Chromium" TIMEOUT 240)
lookat_command_test(Pages.BrowseOpensInChromium
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pages/browse_in_chromium.py $<TARGET_FILE:lookat>
          ${CMAKE_SOURCE_DIR}
  PASS "lookat browse opens in Chromium" TIMEOUT 600)

# The README's Results section quotes the committed results/*/summary.json, number for number.
lookat_command_test(Docs.TheReadmeQuotesTheCommittedResults
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/readme_quotes_results.py ${CMAKE_SOURCE_DIR}
  PASS "the README quotes [0-9]+ intervals" TIMEOUT 60)

# No test without a time limit: reads ctest's own list of this build's tests.
lookat_command_test(Tests.EveryTestHasATimeLimit
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/every_test_has_a_time_limit.py ${CMAKE_CTEST_COMMAND}
          ${CMAKE_BINARY_DIR}
  PASS "tests, each with a time limit" TIMEOUT 60)

# The Python module, as Python users import it (pytest, Debian's Python), each
# test with a time limit (pytest-timeout), and the two examples at a tiny size.
if(TARGET lookat_python)
  set(LOOKAT_PYTHON_ENV ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python LOOKAT_BIN=$<TARGET_FILE:lookat>
      PYTHONDONTWRITEBYTECODE=1)
  lookat_command_test(Python.ModuleTests
    COMMAND ${LOOKAT_PYTHON_ENV} /usr/bin/python3 -m pytest -q -p no:cacheprovider --timeout=240
            ${CMAKE_CURRENT_SOURCE_DIR}/python
    PASS "passed" TIMEOUT 300)
  set_tests_properties(Python.ModuleTests PROPERTIES FAIL_REGULAR_EXPRESSION "failed|error")
  lookat_command_test(Python.ExampleEvaluatesAShippedPolicyAsLookatEvalDoes
    COMMAND ${LOOKAT_PYTHON_ENV} /usr/bin/python3 ${CMAKE_SOURCE_DIR}/examples/python/evaluate_shipped.py
            ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/format1_policies/pick_place_L_E --seed 3000000 --episodes 2
            --lookat $<TARGET_FILE:lookat>
    PASS "lookat eval agrees on 2 of 2 rollouts" TIMEOUT 300)
  lookat_command_test(Python.ExampleTrainsInPyTorchAndEvaluatesInAVectorEnv
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/bc_example.sh $<TARGET_FILE:lookat> /usr/bin/python3
            ${CMAKE_BINARY_DIR}/python ${CMAKE_SOURCE_DIR}/examples/python/train_bc.py
    PASS "BC: success [0-2]/2 in a lookat VectorEnv" TIMEOUT 300)
endif()

