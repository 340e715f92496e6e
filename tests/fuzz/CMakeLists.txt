# libFuzzer targets, built with -DLOOKAT_FUZZ=ON and clang; scripts/fuzz.sh runs
# each for a while on its committed seed corpus (corpus/<target>/).
add_executable(fuzz_ik_json_lines ik_json_lines_fuzz.cpp ${CMAKE_SOURCE_DIR}/src/cli/json_lines.cpp)
target_include_directories(fuzz_ik_json_lines PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(fuzz_ik_json_lines PRIVATE lookat_ik nlohmann_json::nlohmann_json)
add_executable(fuzz_config config_fuzz.cpp)
target_link_libraries(fuzz_config PRIVATE lookat_policy_config lookat_study)
foreach(t fuzz_ik_json_lines fuzz_config)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()
