cmake_minimum_required(VERSION 3.22)
project(lookat VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)  # GCC 12 false positive on std::string concatenation (GCC bug 105329)
endif()

option(LOOKAT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(LOOKAT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets (tests/fuzz) need clang; every library is instrumented for them.
option(LOOKAT_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(LOOKAT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LOOKAT_FUZZ needs clang: configure with CC=clang CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# base: what every module uses (atomic files, JSON files, number text, FNV-1a,
# CPU features, joins, the test seam and the statistics); no other module.
add_library(lookat_base src/base/atomic_file.cpp src/base/test_seam.cpp src/base/statistics.cpp
  src/base/cpu.h src/base/fnv1a.h src/base/json_file.h src/base/number_text.h src/base/text.h)
target_include_directories(lookat_base PUBLIC src)
target_link_libraries(lookat_base PUBLIC nlohmann_json::nlohmann_json)

# observation/mode.h: the observation modes, which the policy's settings name
# (header only, so that the policy alone builds without the simulator).
add_library(lookat_observation_mode INTERFACE src/observation/mode.h)
target_include_directories(lookat_observation_mode INTERFACE src)

# policy: the settings (no libtorch) ...
find_package(yaml-cpp REQUIRED)
# Embeds configs/<folder>/*.yaml in a generated header, so the binary needs no files at run time.
function(lookat_embed_yaml folder header namespace array)
  file(GLOB files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/configs/${folder}/*.yaml)
  add_custom_command(OUTPUT ${header}
    COMMAND ${CMAKE_COMMAND} -DPRESET_DIR=${CMAKE_SOURCE_DIR}/configs/${folder} -DOUT=${header}
            -DNAMESPACE=${namespace} -DARRAY=${array} -P ${CMAKE_SOURCE_DIR}/cmake/embed_presets.cmake
    DEPENDS ${files} ${CMAKE_SOURCE_DIR}/cmake/embed_presets.cmake
    COMMENT "Embedding configs/${folder}")
endfunction()
set(LOOKAT_PRESETS_HEADER ${CMAKE_BINARY_DIR}/generated/policy/presets.h)
lookat_embed_yaml(policy ${LOOKAT_PRESETS_HEADER} lookat::policy kPresets)
add_library(lookat_policy_config src/policy/config.cpp src/policy/schedule.cpp src/policy/yaml_settings.cpp src/policy/clock.h
  ${LOOKAT_PRESETS_HEADER})
target_include_directories(lookat_policy_config PUBLIC src PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(lookat_policy_config PUBLIC Eigen3::Eigen yaml-cpp lookat_base lookat_observation_mode
                      PRIVATE nlohmann_json::nlohmann_json)

# The networks, the only sources that include libtorch besides the rest of
# policy below; with the settings, all a GPU machine needs (LOOKAT_POLICY_ONLY).
# A CUDA libtorch: -DTorch_DIR=.../share/cmake/Torch (scripts/build.sh: LOOKAT_TORCH_DIR).
# Under pip (scikit-build-core) the build environment's site-packages are on the
# search path, and a PyPI torch there would be found first: the C++ policy is
# written for Debian's libtorch 1.13, so take that one unless Torch_DIR is given.
if(SKBUILD AND NOT DEFINED Torch_DIR AND EXISTS /usr/lib/x86_64-linux-gnu/cmake/Torch/TorchConfig.cmake)
  set(Torch_DIR /usr/lib/x86_64-linux-gnu/cmake/Torch)
endif()
find_package(Torch REQUIRED)
add_library(lookat_policy_core src/policy/network.cpp src/policy/mish.cpp src/policy/mish_kernels.cpp src/policy/adamw.cpp src/policy/diffusion.cpp
            src/policy/bench.cpp src/policy/flop_counter.cpp src/policy/gpu_check.cpp)
# The Mish loops only: fast-math lets GCC call glibc's vector expf (libmvec).
set_source_files_properties(src/policy/mish_kernels.cpp PROPERTIES COMPILE_OPTIONS "-ffast-math;-fopenmp-simd")
# The AdamW loop: sqrt without errno, so that it vectorises.
set_source_files_properties(src/policy/adamw.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fopenmp-simd")
target_link_libraries(lookat_policy_core PUBLIC lookat_policy_config ${TORCH_LIBRARIES} PRIVATE nlohmann_json::nlohmann_json mvec)
target_compile_options(lookat_policy_core PRIVATE -Wno-unused-parameter)
add_executable(lookat-gpu-check src/cli/gpu_check_main.cpp)
target_link_libraries(lookat-gpu-check PRIVATE lookat_policy_core CLI11::CLI11)
set_target_properties(lookat-gpu-check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

option(LOOKAT_POLICY_ONLY "Build only the policy's networks and lookat-gpu-check: no simulator, IK or datasets" OFF)
if(LOOKAT_POLICY_ONLY)
  return()
endif()

find_package(NLopt REQUIRED)

# Each module is one library that links only the modules it uses; the graph has no cycles.
add_library(lookat_geometry src/geometry/rotation.cpp)
target_include_directories(lookat_geometry PUBLIC src)
target_link_libraries(lookat_geometry PUBLIC Eigen3::Eigen)

add_library(lookat_robot src/robot/robot_model.cpp src/robot/kinematics.cpp src/robot/mjcf.cpp)
target_link_libraries(lookat_robot PUBLIC lookat_geometry)

add_library(lookat_ik src/ik/ik_solver.cpp src/ik/objective.cpp src/ik/stage_residuals.h)
target_link_libraries(lookat_ik PUBLIC lookat_robot PRIVATE NLopt::nlopt)

# KDL's IK on the same arm, the reference of `lookat bench ik` (Orocos KDL).
find_package(orocos_kdl REQUIRED)
add_library(lookat_ik_kdl src/ik/kdl_reference.cpp)
target_include_directories(lookat_ik_kdl PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(lookat_ik_kdl PUBLIC lookat_ik PRIVATE ${orocos_kdl_LIBRARIES})

add_library(lookat_spaces src/spaces/spaces.cpp)
target_link_libraries(lookat_spaces PUBLIC lookat_ik)

find_package(mujoco REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS EGL)
find_library(OSMESA_LIBRARY OSMesa REQUIRED)
add_library(lookat_sim src/sim/world.cpp src/sim/gl_context.cpp src/sim/media.cpp src/sim/visibility.cpp
  src/sim/tasks/common.cpp src/sim/tasks/pick_place.cpp src/sim/tasks/microwave.cpp
  src/sim/image.h src/sim/task.h src/sim/world_internals.h)
target_link_libraries(lookat_sim PUBLIC lookat_robot PRIVATE mujoco::mujoco OpenGL::EGL ${OSMESA_LIBRARY} stb)

# The viewer window onto a world (GLFW on EGL), part of sim; only the window's users link it.
find_package(glfw3 3.3 REQUIRED)
add_library(lookat_viewer src/sim/viewer.cpp)
target_include_directories(lookat_viewer PUBLIC src)
target_link_libraries(lookat_viewer PUBLIC lookat_sim PRIVATE mujoco::mujoco glfw)

find_package(HDF5 REQUIRED COMPONENTS C)
# The commit the binary is built from, checked at every build.
add_custom_target(lookat_commit_header
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/lookat_commit.h
          -P ${CMAKE_SOURCE_DIR}/cmake/write_commit.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/lookat_commit.h)
# c-blosc: the compressor of zarr stores (lookat convert --to zarr).
find_path(BLOSC_INCLUDE_DIR blosc.h REQUIRED)
find_library(BLOSC_LIBRARY blosc REQUIRED)
add_library(lookat_data src/data/dataset.cpp src/data/normalizer.cpp src/data/provenance.cpp
  src/data/zarr.cpp src/data/rollout_table.cpp src/data/episode.h)
add_dependencies(lookat_data lookat_commit_header)
target_include_directories(lookat_data PRIVATE ${CMAKE_BINARY_DIR}/generated ${BLOSC_INCLUDE_DIR})
target_link_libraries(lookat_data PUBLIC lookat_robot lookat_base PRIVATE ${HDF5_C_LIBRARIES} ${BLOSC_LIBRARY} nlohmann_json::nlohmann_json)
target_include_directories(lookat_data PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(lookat_data PRIVATE ${HDF5_C_DEFINITIONS})

add_library(lookat_expert src/expert/expert.cpp src/expert/collect.cpp)
target_link_libraries(lookat_expert PUBLIC lookat_sim lookat_ik lookat_data PRIVATE lookat_base nlohmann_json::nlohmann_json)
target_compile_definitions(lookat_expert PRIVATE LOOKAT_VERSION="${PROJECT_VERSION}")

# observation: what the policy sees in each mode, from a dataset frame or a live world.
add_library(lookat_observation src/observation/observation.cpp)
target_link_libraries(lookat_observation PUBLIC lookat_spaces lookat_observation_mode)

# ... training on datasets, data-parallel ranks and the inference policy.
add_library(lookat_policy src/policy/corpus.cpp src/policy/batches.cpp src/policy/run_files.cpp
  src/policy/trainer.cpp src/policy/policy.cpp src/policy/ranks.cpp src/policy/data_parallel.cpp)
target_link_libraries(lookat_policy PUBLIC lookat_policy_core lookat_observation PRIVATE lookat_data ${TORCH_LIBRARIES}
  nlohmann_json::nlohmann_json)
# USE_C10D_GLOO: Debian's libtorch is built with Gloo; its c10d headers declare
# ProcessGroupGloo only with this set (and need libgloo-dev's headers).
target_compile_definitions(lookat_policy PRIVATE LOOKAT_VERSION="${PROJECT_VERSION}" USE_C10D_GLOO)
target_compile_options(lookat_policy PRIVATE -Wno-unused-parameter)

# env: a task as an environment (actions in a space, observations through the contract).
add_library(lookat_env src/env/action.cpp src/env/env.cpp src/env/vector_env.cpp)
target_link_libraries(lookat_env PUBLIC lookat_sim lookat_spaces lookat_observation)

# The viewpoint ablation's names: no libtorch, so the study can use them.
add_library(lookat_ablation src/eval/ablation.cpp)
target_include_directories(lookat_ablation PUBLIC src)
# The rollout loop for any actor: no libtorch, no analysis.
add_library(lookat_eval src/eval/rollouts.cpp)
target_link_libraries(lookat_eval PUBLIC lookat_sim lookat_spaces lookat_env lookat_ablation lookat_observation lookat_data
                      PRIVATE lookat_policy_config lookat_expert lookat_base nlohmann_json::nlohmann_json)
# A trained policy as its actor, and lookat eval's evaluation of one: the part of eval that links libtorch.
add_library(lookat_eval_policy src/eval/policy_actor.cpp src/eval/evaluate.cpp)
target_link_libraries(lookat_eval_policy PUBLIC lookat_eval lookat_policy PRIVATE lookat_data lookat_base
                      nlohmann_json::nlohmann_json)

find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3)
add_library(lookat_analysis src/analysis/frequency.cpp src/analysis/plot.cpp src/analysis/report.cpp
  src/analysis/claims.cpp src/analysis/pages.cpp src/analysis/viewpoint.cpp src/analysis/target_view.cpp
  src/analysis/interval_text.h)
target_link_libraries(lookat_analysis PUBLIC lookat_spaces lookat_sim lookat_base PRIVATE lookat_data PkgConfig::PLPLOT PkgConfig::FFTW
  nlohmann_json::nlohmann_json)

# teleop: demonstrations by a person (the command layer, the session, the devices, the window).
pkg_check_modules(SDL2 REQUIRED IMPORTED_TARGET sdl2)
find_library(SPNAV_LIBRARY spnav REQUIRED)
add_library(lookat_teleop src/teleop/command.cpp src/teleop/session.cpp src/teleop/devices.cpp src/teleop/live.cpp)
target_include_directories(lookat_teleop PUBLIC src)
target_link_libraries(lookat_teleop PUBLIC lookat_sim lookat_viewer lookat_ik PRIVATE lookat_base lookat_expert lookat_data lookat_geometry
  nlohmann_json::nlohmann_json PkgConfig::SDL2 ${SPNAV_LIBRARY})

# view: playing back datasets and rollouts in the viewer.
add_library(lookat_view src/view/playback.cpp src/view/browse.cpp src/view/episode_frames.cpp)
target_include_directories(lookat_view PUBLIC src)
target_link_libraries(lookat_view PUBLIC lookat_viewer PRIVATE lookat_base lookat_data lookat_spaces lookat_ik nlohmann_json::nlohmann_json)

# study: the comparative study as one resumable job; its configs are embedded too.
set(LOOKAT_STUDY_HEADER ${CMAKE_BINARY_DIR}/generated/study/configs.h)
lookat_embed_yaml(study ${LOOKAT_STUDY_HEADER} lookat::study kStudyConfigs)
add_library(lookat_study src/study/config.cpp src/study/child_process.cpp src/study/stage_lock.cpp src/study/layout.cpp
  src/study/cost_model.cpp src/study/progress.cpp src/study/run_outputs.cpp src/study/worker_pool.cpp src/study/runner.cpp
  src/study/stages.cpp src/study/export.cpp src/study/gather.cpp src/study/slurm.cpp src/study/binary.cpp src/study/study.h
  ${LOOKAT_STUDY_HEADER})
target_include_directories(lookat_study PUBLIC src PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(lookat_study PUBLIC lookat_policy_config lookat_spaces PRIVATE lookat_base lookat_analysis lookat_ablation lookat_expert lookat_data
  lookat_sim lookat_spaces lookat_observation yaml-cpp nlohmann_json::nlohmann_json)

add_library(lookat_cli_lib
  src/cli/cmd_spaces.cpp src/cli/cmd_kinematics.cpp src/cli/cmd_bench_ik.cpp
  src/cli/cmd_mjcf.cpp src/cli/json_lines.cpp
  src/cli/cmd_data.cpp src/cli/cmd_bench_sim.cpp src/cli/cmd_bench_env.cpp src/cli/cmd_bench_policy.cpp src/cli/cmd_train.cpp src/cli/cmd_eval.cpp src/cli/cmd_compare.cpp src/cli/cmd_export.cpp src/cli/cmd_freq.cpp src/cli/cmd_visibility.cpp src/cli/cmd_teleop.cpp src/cli/cmd_view.cpp src/cli/cmd_study.cpp src/cli/progress.cpp
  src/cli/interrupt.cpp src/cli/app.cpp src/cli/commands.h)
target_include_directories(lookat_cli_lib PUBLIC src)
target_link_libraries(lookat_cli_lib PRIVATE lookat_ik_kdl PUBLIC lookat_base lookat_spaces lookat_expert lookat_policy lookat_eval_policy lookat_analysis lookat_study lookat_teleop lookat_view
  nlohmann_json::nlohmann_json
  CLI11::CLI11)
target_compile_definitions(lookat_cli_lib PUBLIC LOOKAT_VERSION="${PROJECT_VERSION}")

# The Python module (import lookat): pybind11 bindings of the modules' public
# headers, one file per module, built into build/python/lookat.
option(LOOKAT_PYTHON "Build the Python module (needs pybind11-dev and python3-dev)" ON)
if(LOOKAT_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, with its numpy and h5py (not a pyenv shim on PATH)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG)
endif()
if(LOOKAT_PYTHON AND pybind11_FOUND)
  # What both extensions share: the numpy checks, the observation and evaluation dicts.
  add_library(lookat_python_common STATIC src/python/helpers.cpp src/python/observation.cpp src/python/eval.cpp
              src/python/bindings.h)
  target_link_libraries(lookat_python_common PUBLIC pybind11::module lookat_env lookat_eval)
  # The core extension: no libtorch, so that it loads beside a user's own torch.
  pybind11_add_module(lookat_python src/python/module.cpp src/python/robot.cpp src/python/ik.cpp src/python/spaces.cpp
    src/python/env.cpp src/python/expert.cpp src/python/data.cpp)
  set_target_properties(lookat_python PROPERTIES OUTPUT_NAME _lookat)
  target_link_libraries(lookat_python PRIVATE lookat_python_common lookat_spaces lookat_env lookat_expert lookat_data)
  # The policy extension: the trained policy and its evaluation, on Debian's libtorch.
  pybind11_add_module(lookat_python_policy src/python/policy_module.cpp src/python/policy.cpp src/python/eval_policy.cpp)
  set_target_properties(lookat_python_policy PROPERTIES OUTPUT_NAME _lookat_policy)
  target_link_libraries(lookat_python_policy PRIVATE lookat_python_common lookat_policy lookat_eval_policy)
  set_target_properties(lookat_python lookat_python_policy PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/lookat)
  # The libraries a shared module links are built position-independent.
  set_target_properties(lookat_geometry lookat_robot lookat_ik lookat_spaces lookat_sim lookat_observation lookat_env
                        lookat_expert lookat_data lookat_policy_config lookat_policy_core lookat_policy lookat_ablation
                        lookat_eval lookat_eval_policy lookat_base lookat_python_common
                        PROPERTIES POSITION_INDEPENDENT_CODE ON)
  file(GLOB LOOKAT_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/python/lookat/*.py)
  foreach(file ${LOOKAT_PYTHON_SOURCES})
    get_filename_component(name ${file} NAME)
    configure_file(${file} ${CMAKE_BINARY_DIR}/python/lookat/${name} COPYONLY)
  endforeach()
  if(SKBUILD)
    # pip install . (scikit-build-core): the extensions go beside python/lookat's files in the wheel.
    install(TARGETS lookat_python lookat_python_policy LIBRARY DESTINATION lookat)
  endif()
elseif(LOOKAT_PYTHON)
  message(WARNING "pybind11 was not found: no Python module (scripts/install-deps.sh installs pybind11-dev)")
endif()

add_executable(lookat src/cli/main.cpp)
target_link_libraries(lookat PRIVATE lookat_cli_lib)
set_target_properties(lookat PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(LOOKAT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# The module graph as CMake holds it (each target's sources and the targets it
# links), for the test that every #include between modules is a declared edge.
get_property(lookat_targets DIRECTORY ${CMAKE_SOURCE_DIR} PROPERTY BUILDSYSTEM_TARGETS)
set(lookat_graph "")
foreach(target ${lookat_targets})
  get_target_property(type ${target} TYPE)
  if(target MATCHES "^lookat" AND type MATCHES "LIBRARY|EXECUTABLE")
    string(APPEND lookat_graph "${target}\t$<JOIN:$<TARGET_PROPERTY:${target},SOURCES>,;>"
           "\t$<JOIN:$<TARGET_PROPERTY:${target},LINK_LIBRARIES>,;>"
           "\t$<JOIN:$<TARGET_PROPERTY:${target},INTERFACE_LINK_LIBRARIES>,;>\n")
  endif()
endforeach()
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/module_graph.tsv CONTENT "${lookat_graph}")

option(LOOKAT_BUILD_TESTS "Build the unit tests" ON)
if(LOOKAT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
