find_package(GTest REQUIRED)
find_package(mujoco REQUIRED)
include(GoogleTest)

# Every test has a time limit (seconds): a hung test fails by name instead of
# holding CI. Tests.EveryTestHasATimeLimit (below) checks that none lacks one.
set(LOOKAT_TEST_TIMEOUT 300)

# Two tiers, as ctest labels: `fast` (the unit tests of every module, run
# between edits: ctest -L fast, scripts/test.sh --fast) and `slow` (whole
# collections, trainings, studies and browsers). Every test has one
# (Tests.EveryTestHasATimeLimit checks it).
set(LOOKAT_TIERS fast slow)

# One executable per module, mirroring src/; TIER is its tests' label; TIMEOUT
# overrides the limit of each of its tests; PROPERTIES are further ctest
# properties of each (a fixture it needs).
function(lookat_test name)
  cmake_parse_arguments(T "" "TIMEOUT;TIER" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT ${LOOKAT_TEST_TIMEOUT})
  endif()
  if(NOT T_TIER IN_LIST LOOKAT_TIERS)
    message(FATAL_ERROR "lookat_test(${name}): TIER must be one of ${LOOKAT_TIERS}")
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS ${T_TIER} ${T_PROPERTIES})
endfunction()

# A test that runs a command; PASS names the line its output must hold.
function(lookat_command_test name)
  cmake_parse_arguments(T "" "TIMEOUT;PASS;TIER" "COMMAND" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT ${LOOKAT_TEST_TIMEOUT})
  endif()
  if(NOT T_TIER IN_LIST LOOKAT_TIERS)
    message(FATAL_ERROR "lookat_command_test(${name}): TIER must be one of ${LOOKAT_TIERS}")
  endif()
  add_test(NAME ${name} COMMAND ${T_COMMAND})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS ${T_TIER})
  if(T_PASS)
    set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${T_PASS}")
  endif()
endfunction()

lookat_test(test_base TIER fast SOURCES base/statistics_test.cpp base/fnv1a_test.cpp LIBS lookat_base)
lookat_test(test_geometry TIER fast SOURCES geometry/rotation_test.cpp LIBS lookat_geometry)
lookat_test(test_robot TIER fast SOURCES robot/kinematics_test.cpp robot/mjcf_test.cpp
            LIBS lookat_robot mujoco::mujoco)
lookat_test(test_ik TIER fast SOURCES ik/ik_solver_test.cpp ik/tcp_constrained_test.cpp LIBS lookat_ik lookat_ik_kdl)
lookat_test(test_spaces TIER fast SOURCES spaces/spaces_test.cpp LIBS lookat_spaces)
lookat_test(test_sim TIER fast SOURCES sim/world_test.cpp sim/visibility_test.cpp LIBS lookat_sim lookat_ik)
lookat_test(test_expert TIER fast SOURCES expert/expert_test.cpp LIBS lookat_expert lookat_spaces)
lookat_test(test_data TIER fast SOURCES data/dataset_test.cpp data/normalizer_test.cpp data/provenance_test.cpp data/rollout_table_test.cpp LIBS lookat_data lookat_expert ${HDF5_C_LIBRARIES})
target_include_directories(test_data PRIVATE ${HDF5_C_INCLUDE_DIRS})  # to write a format-1 file as old lookat did
lookat_test(test_observation TIER fast SOURCES observation/observation_test.cpp LIBS lookat_observation lookat_sim)
lookat_test(test_policy TIER slow SOURCES policy/policy_test.cpp policy/mish_test.cpp policy/adamw_test.cpp policy/data_parallel_test.cpp policy/clock_test.cpp
            LIBS lookat_policy lookat_data ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json)
target_include_directories(test_policy PRIVATE ${CMAKE_SOURCE_DIR}/src)
add_dependencies(test_policy lookat)  # the data-parallel tests start ranks of the real binary
target_compile_definitions(test_policy PRIVATE LOOKAT_BIN="$<TARGET_FILE:lookat>" LOOKAT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
lookat_test(test_env TIER fast SOURCES env/env_test.cpp LIBS lookat_env lookat_expert)
lookat_test(test_eval TIER slow SOURCES eval/evaluate_test.cpp LIBS lookat_eval_policy lookat_expert lookat_policy)
lookat_test(test_analysis TIER fast SOURCES analysis/analysis_test.cpp analysis/target_view_test.cpp
            LIBS lookat_analysis lookat_data lookat_expert stb)
lookat_test(test_view TIER fast SOURCES view/episode_frames_test.cpp LIBS lookat_view lookat_expert)
lookat_test(test_teleop TIER fast SOURCES teleop/teleop_test.cpp LIBS lookat_teleop lookat_data)
lookat_test(test_study TIER fast SOURCES study/config_test.cpp study/stage_lock_test.cpp study/runner_parts_test.cpp
            LIBS lookat_study lookat_policy_config)
# Progress, rate and ETA (no binary).
lookat_test(test_progress TIER fast SOURCES cli/progress_test.cpp LIBS lookat_cli_lib)
# The CLI tests drive the real binary: each subcommand's help, errors and short
# answers (fast); whole collections and trainings, studies, and runs killed and
# resumed (slow).
# The smoke study, run once and shared (a ctest fixture): the study tests read
# it, and copy it before they change it. Outside any git work tree, where a
# study names its files relative to itself; one folder per build tree.
string(MD5 LOOKAT_BUILD_ID "${CMAKE_BINARY_DIR}")
string(SUBSTRING "${LOOKAT_BUILD_ID}" 0 12 LOOKAT_BUILD_ID)
set(LOOKAT_SMOKE_STUDY /tmp/lookat-test-fixtures-${LOOKAT_BUILD_ID}/smoke-study)
lookat_command_test(CliStudy.SmokeStudyFixture TIER slow TIMEOUT 600
  COMMAND sh -c "rm -rf '${LOOKAT_SMOKE_STUDY}' && '$<TARGET_FILE:lookat>' study --config smoke --out '${LOOKAT_SMOKE_STUDY}'"
  PASS "stages run")
set_tests_properties(CliStudy.SmokeStudyFixture PROPERTIES FIXTURES_SETUP smoke_study)
foreach(part IN ITEMS "cli;fast" "cli_data;slow" "cli_study;slow" "cli_kill;slow")
  list(GET part 0 stem)
  list(GET part 1 tier)
  set(extra)
  if(stem STREQUAL "cli_study")
    set(extra PROPERTIES FIXTURES_REQUIRED smoke_study)
  endif()
  lookat_test(test_${stem} TIER ${tier} SOURCES cli/${stem}_test.cpp LIBS lookat_cli_lib stb TIMEOUT 900 ${extra})
  add_dependencies(test_${stem} lookat)
  target_compile_definitions(test_${stem} PRIVATE LOOKAT_BIN="$<TARGET_FILE:lookat>"
                             LOOKAT_SMOKE_STUDY="${LOOKAT_SMOKE_STUDY}" LOOKAT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endforeach()

# The GPU check's own path, run on the CPU (on a CUDA machine: scripts/gpu-check.sh).
lookat_command_test(Policy.GpuCheckPassesOnTheCpu TIER fast
  COMMAND $<TARGET_FILE:lookat-gpu-check> --preset tiny --obs image --image 32 --batch 8 --allow-cpu
  PASS "\"passed\":true")

# lookat convert's zarr store as Python's zarr (and so diffusion_policy) reads
# it, and the store converted back to the same bytes.
lookat_command_test(Data.ZarrStoreReadsInPythonAndConvertsBackExactly TIER slow
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/data/zarr_round_trip.py $<TARGET_FILE:lookat>
  PASS "converts back to the same dataset")

# The dataset as h5py (and so robomimic) users read it.
lookat_command_test(Data.H5pyReadsTheDataset TIER slow
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/data/h5py_reads_dataset.py $<TARGET_FILE:lookat>)

# The keyboard device through real X key events on a virtual display.
lookat_command_test(Teleop.TheKeyboardDrivesTheGripperThroughTheWindow TIER slow
  COMMAND xvfb-run -a -s "-screen 0 1400x900x24" ${CMAKE_CURRENT_SOURCE_DIR}/teleop/keyboard_under_xvfb.sh
          $<TARGET_FILE:lookat>
  PASS "the keyboard drove the gripper along" TIMEOUT 120)

# The study's web page, opened from file:// in headless Chromium (DevTools protocol).
lookat_command_test(Pages.TheStudysPageOpensInChromium TIER slow
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pages/report_page_in_chromium.py $<TARGET_FILE:lookat>
          ${CMAKE_SOURCE_DIR}
  PASS "the study's page opens in Chromium" TIMEOUT 240)
lookat_command_test(Pages.BrowseOpensInChromium TIER slow
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pages/browse_in_chromium.py $<TARGET_FILE:lookat>
          ${CMAKE_SOURCE_DIR}
  PASS "lookat browse opens in Chromium" TIMEOUT 600)

# The README's Results section quotes the committed results/*/summary.json, number for number.
lookat_command_test(Docs.TheReadmeQuotesTheCommittedResults TIER fast
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/readme_quotes_results.py ${CMAKE_SOURCE_DIR}
  PASS "the README quotes [0-9]+ intervals" TIMEOUT 60)

# No test without a time limit: reads ctest's own list of this build's tests.
lookat_command_test(Tests.EveryTestHasATimeLimit TIER fast
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/every_test_has_a_time_limit.py ${CMAKE_CTEST_COMMAND}
          ${CMAKE_BINARY_DIR}
  PASS "tests, each with a time limit" TIMEOUT 60)

# The Python module, as Python users import it (pytest, Debian's Python), each
# test with a time limit (pytest-timeout), and the two examples at a tiny size.
if(TARGET lookat_python)
  set(LOOKAT_PYTHON_ENV ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python LOOKAT_BIN=$<TARGET_FILE:lookat>
      PYTHONDONTWRITEBYTECODE=1)
  lookat_command_test(Python.ModuleTests TIER slow
    COMMAND ${LOOKAT_PYTHON_ENV} /usr/bin/python3 -m pytest -q -p no:cacheprovider --timeout=240
            ${CMAKE_CURRENT_SOURCE_DIR}/python
    PASS "passed" TIMEOUT 300)
  set_tests_properties(Python.ModuleTests PROPERTIES FAIL_REGULAR_EXPRESSION "failed|error")
  lookat_command_test(Python.ExampleEvaluatesAShippedPolicyAsLookatEvalDoes TIER slow
    COMMAND ${LOOKAT_PYTHON_ENV} /usr/bin/python3 ${CMAKE_SOURCE_DIR}/examples/python/evaluate_shipped.py
            ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/format1_policies/pick_place_L_E --seed 3000000 --episodes 2
            --lookat $<TARGET_FILE:lookat>
    PASS "lookat eval agrees on 2 of 2 rollouts" TIMEOUT 300)
  lookat_command_test(Python.ExampleTrainsInPyTorchAndEvaluatesInAVectorEnv TIER slow
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/bc_example.sh $<TARGET_FILE:lookat> /usr/bin/python3
            ${CMAKE_BINARY_DIR}/python ${CMAKE_SOURCE_DIR}/examples/python/train_bc.py
    PASS "BC: success [0-2]/2 in a lookat VectorEnv" TIMEOUT 300)
endif()


# Every #include across modules is a link CMake declares (build/module_graph.tsv).
lookat_command_test(Modules.IncludesAreDeclaredEdges TIER fast
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/modules/includes_are_declared_edges.py ${CMAKE_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/module_graph.tsv
  PASS "each a declared edge" TIMEOUT 60)

# lookat on a Python user's own stack (PyPI's torch, gymnasium, mujoco): pip install .
# into a fresh venv, tests/pypi there, pip wheel . into a second. Skipped, and
# reported so, where scripts/install-deps.sh could not make the PyPI venv.
lookat_command_test(Python.PipInstallOnPyPIStack TIER slow
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pypi/run.sh ${CMAKE_SOURCE_DIR} $<TARGET_FILE:lookat>
  PASS "lookat installs with pip and passes on PyPI's stack" TIMEOUT 1500)
set_tests_properties(Python.PipInstallOnPyPIStack PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: ")

# Every committed study's report (results/*) is what today's binary writes from its files.
lookat_command_test(Results.CommittedReportsRegenerateByteForByte TIER fast
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/study/reports_regenerate.py ${CMAKE_SOURCE_DIR} $<TARGET_FILE:lookat>
  PASS "committed studies regenerate byte for byte" TIMEOUT 300)
