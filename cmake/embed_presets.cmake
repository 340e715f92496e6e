# Writes a header holding the YAML files of a folder (configs/policy/*.yaml,
# configs/study/*.yaml) as an array of {name, yaml}, so that the binary needs
# no files at run time. Arguments: PRESET_DIR, OUT, NAMESPACE, ARRAY.
file(GLOB preset_files "${PRESET_DIR}/*.yaml")
list(SORT preset_files)
file(RELATIVE_PATH source_dir "${CMAKE_CURRENT_LIST_DIR}/.." "${PRESET_DIR}")
set(body "// Generated from ${source_dir}/*.yaml by cmake/embed_presets.cmake.\n#pragma once\n#include <array>\n\nnamespace ${NAMESPACE} {\nstruct EmbeddedYaml { const char* name; const char* yaml; };\ninline constexpr std::array<EmbeddedYaml, ")
list(LENGTH preset_files count)
string(APPEND body "${count}> ${ARRAY} = {{\n")
foreach(f ${preset_files})
  get_filename_component(name "${f}" NAME_WE)
  file(READ "${f}" text)
  string(APPEND body "  {\"${name}\", R\"lookat(${text})lookat\"},\n")
endforeach()
string(APPEND body "}};\n}  // namespace ${NAMESPACE}\n")
file(WRITE "${OUT}.tmp" "${body}")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
